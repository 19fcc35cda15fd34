#include "common/steering_bins.h"

#include <algorithm>
#include <cmath>

namespace alvinn {

float BinLayout::spacing_per_m() const {
  if (uniform()) return 2.0f * kappa_max_per_m / (count - 1);
  return width_at_per_m(0.0f);
}

float BinLayout::width_at_per_m(float curvature_per_m) const {
  if (uniform()) return spacing_per_m();
  // κ(t) = c·sinh(A·t), A = asinh(κmax/c), t = 2p/(N−1) − 1: dκ/dp = c·A·cosh(A·t)·2/(N−1),
  // and cosh(A·t) = sqrt(1 + (κ/c)²).
  const double c = warp_knee_per_m;
  const double k = std::clamp(curvature_per_m, -kappa_max_per_m, kappa_max_per_m);
  const double a = std::asinh(kappa_max_per_m / c);
  return static_cast<float>(c * a * std::sqrt(1.0 + (k / c) * (k / c)) * 2.0 / (count - 1));
}

float BinLayout::position(float curvature_per_m) const {
  if (uniform()) return (curvature_per_m + kappa_max_per_m) / spacing_per_m();
  const double c = warp_knee_per_m;
  const double t = std::asinh(curvature_per_m / c) / std::asinh(kappa_max_per_m / c);
  return static_cast<float>((t + 1.0) * 0.5 * (count - 1));
}

float BinLayout::curvature_at(float p) const {
  // The uniform form is the one model files before the warp were decoded with, to the bit.
  if (uniform()) return -kappa_max_per_m + p * spacing_per_m();
  const double c = warp_knee_per_m;
  const double t = 2.0 * p / (count - 1) - 1.0;
  return static_cast<float>(c * std::sinh(t * std::asinh(kappa_max_per_m / c)));
}

bool BinLayout::more_than_a_bin_apart(double a_per_m, double b_per_m) const {
  if (uniform()) return std::fabs(a_per_m - b_per_m) > spacing_per_m();
  return std::fabs(position(static_cast<float>(a_per_m)) - position(static_cast<float>(b_per_m))) >
         1.0f;
}

int BinLayout::nearest_bin(float curvature_per_m) const {
  const float p = std::round(position(curvature_per_m));
  return static_cast<int>(std::clamp(p, 0.0f, static_cast<float>(count - 1)));
}

bool BinLayout::valid() const {
  return count >= 2 && count <= kMaxBins && std::isfinite(kappa_max_per_m) && kappa_max_per_m > 0 &&
         std::isfinite(sigma_bins) && sigma_bins > 0 && std::isfinite(warp_knee_per_m) &&
         warp_knee_per_m >= 0;
}

namespace {
// A layout warped with the knee both named layouts share (0.0125 1/m).
BinLayout warped_layout(int count, float kappa_max_per_m) {
  BinLayout l;
  l.count = count;
  l.kappa_max_per_m = kappa_max_per_m;
  l.warp_knee_per_m = 0.0125f;
  return l;
}
}  // namespace

BinLayout junction_bin_layout() { return warped_layout(40, 0.125f); }

BinLayout turns_bin_layout() { return warped_layout(46, 0.2f); }

std::optional<BinLayout> bin_layout_named(std::string_view name) {
  if (name == "default") return BinLayout{};
  if (name == "junction") return junction_bin_layout();
  if (name == "turns") return turns_bin_layout();
  return std::nullopt;
}

const char* bin_layout_name(const BinLayout& layout) {
  if (layout == BinLayout{}) return "default";
  if (layout == junction_bin_layout()) return "junction";
  if (layout == turns_bin_layout()) return "turns";
  return "";
}

}  // namespace alvinn
