#include "nets/input_normalisation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "nets/synthetic_road.h"
#include "nets/trainer.h"

namespace alvinn::nets {
namespace {

TEST(PixelNormalisation, FitsTheMeanAndDeviationOfEachPixel) {
  // Three 1x1x3 frames: pixel 0 varies (10, 20, 30), pixel 1 barely (100, 101, 102),
  // pixel 2 never (7): the last two get the floor.
  InMemoryTrainingSet set(SampleShape{1, 1, 3});
  const std::uint8_t f[3][3] = {{10, 100, 7}, {20, 101, 7}, {30, 102, 7}};
  for (const auto& frame : f) set.add(frame, 0.0f);
  InputSpec spec{1, 1, 3};
  fit_pixel_normalisation(set, spec, 4.0f);
  ASSERT_TRUE(spec.per_pixel());
  ASSERT_EQ(spec.pixel_mean.size(), 3u);
  EXPECT_FLOAT_EQ(spec.pixel_mean[0], 20.0f);
  EXPECT_FLOAT_EQ(spec.pixel_mean[1], 101.0f);
  EXPECT_FLOAT_EQ(spec.pixel_mean[2], 7.0f);
  EXPECT_NEAR(spec.pixel_scale[0], 1.0 / std::sqrt(200.0 / 3.0), 1e-6);
  EXPECT_FLOAT_EQ(spec.pixel_scale[1], 0.25f);
  EXPECT_FLOAT_EQ(spec.pixel_scale[2], 0.25f);
}

TEST(PixelNormalisation, NormaliseFramesAppliesEachPixelsValues) {
  InputSpec spec{1, 1, 2};
  spec.pixel_mean = {10.0f, 200.0f};
  spec.pixel_scale = {0.5f, 0.25f};
  Tensor x(2, SampleShape{1, 1, 2});
  const std::uint8_t frames[4] = {14, 100, 10, 255};
  normalise_frames(spec, frames, 2, x);
  EXPECT_FLOAT_EQ(x.data()[0], 2.0f);
  EXPECT_FLOAT_EQ(x.data()[1], -25.0f);
  EXPECT_FLOAT_EQ(x.data()[2], 0.0f);
  EXPECT_FLOAT_EQ(x.data()[3], 13.75f);
}

TEST(PixelNormalisation, WrongShapeOrEmptySetIsRejected) {
  InMemoryTrainingSet set(SampleShape{1, 2, 2});
  InputSpec other{1, 3, 2};
  EXPECT_THROW(fit_pixel_normalisation(set, other), Error);
  InputSpec same{1, 2, 2};
  EXPECT_THROW(fit_pixel_normalisation(set, same), Error);
  EXPECT_FALSE(same.per_pixel());
}

TEST(PixelNormalisation, ModelWithWrongSizedVectorsIsInvalid) {
  InputSpec spec;
  spec.pixel_mean.assign(5, 0.0f);
  spec.pixel_scale.assign(5, 1.0f);
  EXPECT_THROW(make_model("mlp", HeadKind::kBins, BinLayout{}, spec, 1, "test"), Error);
  spec.pixel_mean.assign(960, 0.0f);
  spec.pixel_scale.assign(960, 1.0f);
  spec.pixel_scale[3] = 0.0f;
  EXPECT_THROW(make_model("mlp", HeadKind::kBins, BinLayout{}, spec, 1, "test"), Error);
}

// Camera-like frames: the synthetic road squeezed into 24 gray levels on a bright base, so
// the informative part is a small variation on a large constant (as sky and asphalt are).
InMemoryTrainingSet low_contrast_road(int count, std::uint64_t seed) {
  const InMemoryTrainingSet road = make_synthetic_road(SyntheticRoadConfig{}, count, seed);
  InMemoryTrainingSet out(road.frame_shape());
  std::vector<std::uint8_t> f(static_cast<std::size_t>(road.frame_shape().size()));
  for (std::size_t i = 0; i < road.size(); ++i) {
    for (std::size_t j = 0; j < f.size(); ++j) f[j] = std::uint8_t(200 + road.frame(i)[j] / 11);
    out.add(f.data(), road.curvature_per_m(i));
  }
  return out;
}

TEST(PixelNormalisation, AlvinnMlpLearnsLowContrastFramesWhenCentred) {
  const InMemoryTrainingSet train_set = low_contrast_road(4000, 11);
  const InMemoryTrainingSet val_set = low_contrast_road(1000, 12);
  TrainConfig cfg;
  cfg.epochs = 30;
  cfg.batch = 64;
  cfg.optimizer.learning_rate = 3e-3f;
  cfg.optimizer.schedule = LrSchedule::kCosine;
  cfg.optimizer.total_epochs = cfg.epochs;
  InputSpec spec;
  fit_pixel_normalisation(train_set, spec);
  Model centred = make_model("mlp:H=5", HeadKind::kBins, BinLayout{}, spec, 7, "test");
  train(centred, train_set, &val_set, cfg);
  const Metrics m = evaluate(centred, val_set);
  Model plain = make_model("mlp:H=5", HeadKind::kBins, BinLayout{}, InputSpec{}, 7, "test");
  train(plain, train_set, &val_set, cfg);
  const double uncentred = evaluate(plain, val_set).within_one_bin;
  std::printf("within 1 bin: centred %.3f, uncentred %.3f\n", m.within_one_bin, uncentred);
  // 24 gray levels lose some of the slant; measured 0.94 centred against 0.11 uncentred.
  EXPECT_GE(m.within_one_bin, 0.9);
  EXPECT_GE(m.within_one_bin, uncentred + 0.3);
}

}  // namespace
}  // namespace alvinn::nets
