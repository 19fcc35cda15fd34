#include "render/appearance.h"

#include <gtest/gtest.h>

namespace alvinn::render {
namespace {

bool same(const Appearance& a, const Appearance& b) {
  return a.light_azimuth_rad == b.light_azimuth_rad && a.light_intensity == b.light_intensity &&
         a.road_tone == b.road_tone && a.grass_tone == b.grass_tone &&
         a.marking_wear == b.marking_wear && a.camera_height_offset_m == b.camera_height_offset_m &&
         a.camera_pitch_offset_rad == b.camera_pitch_offset_rad && a.wear_seed == b.wear_seed;
}

TEST(Appearance, DisabledIsAlwaysNominal) {
  const AppearanceRandomisation off;
  EXPECT_TRUE(same(sample_appearance(off, 1), Appearance{}));
  EXPECT_TRUE(same(sample_appearance(off, 999), Appearance{}));
}

TEST(Appearance, SameSeedSameLookOtherSeedOtherLook) {
  AppearanceRandomisation on;
  on.enabled = true;
  EXPECT_TRUE(same(sample_appearance(on, 7), sample_appearance(on, 7)));
  EXPECT_FALSE(same(sample_appearance(on, 7), sample_appearance(on, 8)));
}

TEST(Appearance, SamplesStayWithinTheirRanges) {
  AppearanceRandomisation on;
  on.enabled = true;
  for (std::uint64_t s = 0; s < 200; ++s) {
    const Appearance a = sample_appearance(on, s);
    EXPECT_LE(std::abs(a.light_intensity - 1), on.light_intensity + 1e-12);
    EXPECT_LE(std::abs(a.road_tone - 1), on.road_tone + 1e-12);
    EXPECT_GE(a.marking_wear, 0);
    EXPECT_LT(a.marking_wear, on.marking_wear_max);
    EXPECT_LE(std::abs(a.camera_height_offset_m), on.camera_height_m);
    EXPECT_LE(std::abs(a.camera_pitch_offset_rad), on.camera_pitch_rad);
  }
}

TEST(SplitMix64, KnownFirstOutputs) {
  // Reference values of SplitMix64 seeded with 0 (Vigna's published generator).
  SplitMix64 r(0);
  EXPECT_EQ(r.next(), 0xe220a8397b1dcdafull);
  EXPECT_EQ(r.next(), 0x6e789e6aa1b965f4ull);
}

}  // namespace
}  // namespace alvinn::render
