#include "render/appearance.h"

#include <algorithm>

namespace alvinn::render {

Appearance sample_appearance(const AppearanceRandomisation& r, std::uint64_t seed) {
  Appearance a;
  if (!r.enabled) return a;
  SplitMix64 rng(seed ^ 0x616c76696e6e2d61ull);
  a.light_azimuth_rad += r.light_azimuth_rad * rng.symmetric();
  a.light_elevation_rad =
      std::clamp(a.light_elevation_rad + r.light_elevation_rad * rng.symmetric(), 0.1, 1.5);
  a.light_intensity = std::max(0.1, 1.0 + r.light_intensity * rng.symmetric());
  a.road_tone = std::max(0.1, 1.0 + r.road_tone * rng.symmetric());
  a.grass_tone = std::max(0.1, 1.0 + r.grass_tone * rng.symmetric());
  a.marking_brightness = std::max(0.1, 1.0 - r.marking_brightness * rng.uniform());
  a.marking_wear = std::clamp(r.marking_wear_max * rng.uniform(), 0.0, 0.95);
  a.camera_height_offset_m = r.camera_height_m * rng.symmetric();
  a.camera_pitch_offset_rad = r.camera_pitch_rad * rng.symmetric();
  a.wear_seed = rng.next();
  return a;
}

}  // namespace alvinn::render
