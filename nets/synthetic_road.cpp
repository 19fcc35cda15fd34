#include "nets/synthetic_road.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "common/error.h"

namespace alvinn::nets {
namespace {

// SplitMix64: a tiny portable generator, so frames are identical on every platform.
std::uint64_t next(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
double uniform01(std::uint64_t& s) { return static_cast<double>(next(s) >> 11) * 0x1.0p-53; }
double uniform(std::uint64_t& s, double lo, double hi) { return lo + (hi - lo) * uniform01(s); }
double gaussian(std::uint64_t& s) {
  const double u1 = 1.0 - uniform01(s), u2 = uniform01(s);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace

void render_synthetic_road(const SyntheticRoadConfig& c, float curvature_per_m, float offset_px,
                           std::uint64_t& rng, std::uint8_t* frame) {
  const double u = std::clamp(curvature_per_m / c.kappa_max_per_m, -1.0f, 1.0f);
  const double road = uniform(rng, 150.0, 200.0), grass = uniform(rng, 40.0, 90.0);
  const double half_bottom = uniform(rng, 6.0, 8.0), half_top = uniform(rng, 1.5, 2.5);
  for (int r = 0; r < c.height; ++r) {
    // t = 0 at the bottom row (near), 1 at the top (far).
    const double t = static_cast<double>(c.height - 1 - r) / (c.height - 1);
    const double centre = (c.width - 1) / 2.0 + offset_px - c.bend_px * u * t;
    const double half = half_bottom + (half_top - half_bottom) * t;
    const double left = centre - half + 0.5, right = centre + half + 0.5;
    for (int x = 0; x < c.width; ++x) {
      // Fraction of pixel [x, x+1) covered by the road [left, right): antialiased edges.
      const double cover =
          std::clamp(std::min(right, x + 1.0) - std::max(left, double(x)), 0.0, 1.0);
      const double v = grass + (road - grass) * cover + c.noise * gaussian(rng);
      frame[static_cast<std::size_t>(r) * c.width + x] =
          static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

InMemoryTrainingSet make_synthetic_road(const SyntheticRoadConfig& c, int count,
                                        std::uint64_t seed) {
  ALVINN_CHECK(count >= 0 && c.height >= 2 && c.width >= 2 && c.kappa_max_per_m > 0);
  InMemoryTrainingSet set({1, c.height, c.width});
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(c.height) * c.width);
  std::uint64_t rng = seed;
  for (int i = 0; i < count; ++i) {
    const float k = static_cast<float>(uniform(rng, -c.kappa_max_per_m, c.kappa_max_per_m));
    const float off = static_cast<float>(uniform(rng, -c.max_offset_px, c.max_offset_px));
    render_synthetic_road(c, k, off, rng, frame.data());
    set.add(frame.data(), k);
  }
  return set;
}

}  // namespace alvinn::nets
