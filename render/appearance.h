#pragma once
// Appearance randomisation: seeded variations of light, surface tones, marking wear and
// camera mounting, so a policy can be evaluated on appearance shifts. Off by default.

#include <cstdint>

namespace alvinn::render {

// One concrete appearance of the world. The default is the nominal look.
struct Appearance {
  double light_azimuth_rad = 0.8;      // sun direction, counter-clockwise from +x [rad]
  double light_elevation_rad = 0.9;    // sun above the horizon [rad]
  double light_intensity = 1.0;        // multiplies all lit colours (1 = nominal)
  double road_tone = 1.0;              // multiplies the road and junction colour
  double grass_tone = 1.0;             // multiplies the grass colour
  double marking_brightness = 1.0;     // multiplies the marking colours
  double marking_wear = 0.0;           // fraction of marking length worn away, [0, 1)
  double camera_height_offset_m = 0;   // added to the camera height [m]
  double camera_pitch_offset_rad = 0;  // added to the camera tilt [rad]
  std::uint64_t wear_seed = 0;         // which marking pieces wear away
};

// How far each appearance parameter may stray from nominal when randomising (uniform,
// symmetric unless noted). `enabled = false` (the default) always gives the nominal look.
struct AppearanceRandomisation {
  bool enabled = false;
  double light_azimuth_rad = 3.14159265358979;  // ± around nominal
  double light_elevation_rad = 0.4;             // ± around nominal
  double light_intensity = 0.3;                 // ± fraction
  double road_tone = 0.3;                       // ± fraction
  double grass_tone = 0.3;                      // ± fraction
  double marking_brightness = 0.3;              // − fraction (markings only fade)
  double marking_wear_max = 0.5;                // wear drawn from [0, max)
  double camera_height_m = 0.1;                 // ± [m]
  double camera_pitch_rad = 0.035;              // ± [rad] (about 2 degrees)
};

// The appearance for `seed`: nominal when randomisation is disabled, otherwise every
// parameter drawn independently. Same seed, same appearance, on every platform.
Appearance sample_appearance(const AppearanceRandomisation& ranges, std::uint64_t seed);

// A small portable PRNG (SplitMix64) so appearances and wear are identical everywhere.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  // Next 64 random bits.
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [-1, 1).
  double symmetric() { return 2.0 * uniform() - 1.0; }

 private:
  std::uint64_t state_;
};

}  // namespace alvinn::render
