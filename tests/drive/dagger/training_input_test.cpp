// The bridge from recorded datasets to the trainer.
#include "drive/dagger/training_input.h"

#include <gtest/gtest.h>

namespace alvinn::drive {
namespace {

TEST(TrainingInput, FillReordersChannelsAndCopiesLabels) {
  datasets::SampleSet s;
  s.rows = 2;
  s.cols = 3;
  s.channels = 2;
  for (int i = 0; i < 2; ++i) {
    for (int p = 0; p < 6; ++p) {
      s.frames.push_back(static_cast<std::uint8_t>(100 * i + p));       // channel 0
      s.frames.push_back(static_cast<std::uint8_t>(100 * i + 50 + p));  // channel 1
    }
    s.curvature_per_m.push_back(0.01 * (i + 1));
    s.bin.push_back(i);
    s.weight.push_back(0.5f + i);
    s.episode.push_back(0);
  }
  const SampleSetTrainingSet t(std::move(s));
  EXPECT_EQ(t.size(), 2u);
  EXPECT_EQ(t.frame_shape(), (nets::SampleShape{2, 2, 3}));
  const std::size_t idx[] = {1, 0};
  std::uint8_t frames[24];
  float k[2], w[2];
  t.fill(idx, frames, k, w);
  EXPECT_EQ(frames[0], 100);  // sample 1, channel 0, pixel 0
  EXPECT_EQ(frames[5], 105);  // channel 0, pixel 5
  EXPECT_EQ(frames[6], 150);  // channel 1 plane starts after 6 pixels
  EXPECT_EQ(frames[12], 0);   // sample 0
  EXPECT_EQ(frames[18], 50);
  EXPECT_FLOAT_EQ(k[0], 0.02f);
  EXPECT_FLOAT_EQ(w[1], 0.5f);
}

}  // namespace
}  // namespace alvinn::drive
