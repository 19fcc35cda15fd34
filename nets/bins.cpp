#include "nets/bins.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace alvinn::nets {
namespace {

// Half-width [bins] of the window used by centre of mass and by the Gaussian fit.
constexpr int kWindow = 3;

int argmax(std::span<const float> a) {
  return static_cast<int>(std::max_element(a.begin(), a.end()) - a.begin());
}

float clamp_curvature(const BinLayout& l, float k) {
  return std::clamp(k, -l.kappa_max_per_m, l.kappa_max_per_m);
}

// Centre of mass of a window around the peak, with the window made symmetric about the
// peak where the range ends cut it (so a hump at an edge is not pulled inwards).
float centre_of_mass(std::span<const float> a, int peak) {
  const int n = static_cast<int>(a.size());
  const int half = std::min({kWindow, peak, n - 1 - peak});
  double sum = 0.0, moment = 0.0;
  for (int i = peak - half; i <= peak + half; ++i) {
    const double v = std::max(0.0f, a[i]);
    sum += v;
    moment += v * i;
  }
  return sum > 0.0 ? static_cast<float>(moment / sum) : static_cast<float>(peak);
}

}  // namespace

void encode_bins(const BinLayout& layout, float curvature_per_m, std::span<float> out) {
  ALVINN_CHECK(static_cast<int>(out.size()) == layout.count);
  const double centre = layout.position(clamp_curvature(layout, curvature_per_m));
  const double inv_two_var = 1.0 / (2.0 * layout.sigma_bins * layout.sigma_bins);
  double sum = 0.0;
  for (int i = 0; i < layout.count; ++i) {
    const double d = i - centre;
    const double v = std::exp(-d * d * inv_two_var);
    out[i] = static_cast<float>(v);
    sum += v;
  }
  for (auto& v : out) v = static_cast<float>(v / sum);
}

float decode_bins(const BinLayout& layout, std::span<const float> a, BinDecode method) {
  ALVINN_CHECK(static_cast<int>(a.size()) == layout.count);
  const int peak = argmax(a);
  float pos = static_cast<float>(peak);
  if (method == BinDecode::kCentreOfMass) {
    pos = centre_of_mass(a, peak);
  } else if (method == BinDecode::kGaussianFit) {
    // A Gaussian hump is a parabola in log space: fit log a_i = c0 + c1·d + c2·d²
    // (d = i − peak) by least squares over the window, weighting each point by a_i² (the
    // usual correction for fitting in log space, so the noisy tails count little). The
    // vertex −c1 / (2·c2) is the centre; truncation at the range ends does not bias it.
    const int n = layout.count;
    const int lo = std::max(0, peak - kWindow), hi = std::min(n - 1, peak + kWindow);
    const double floor_v = static_cast<double>(a[peak]) * 1e-6;
    double s[5] = {0, 0, 0, 0, 0}, t[3] = {0, 0, 0};
    int used = 0;
    for (int i = lo; i <= hi; ++i) {
      const double v = a[i];
      if (!(v > floor_v)) continue;
      const double d = i - peak, w = v * v, y = std::log(v);
      double dp = 1.0;
      for (int p = 0; p < 5; ++p, dp *= d) {
        s[p] += w * dp;
        if (p < 3) t[p] += w * dp * y;
      }
      ++used;
    }
    bool ok = false;
    if (used >= 3) {
      // Solve the 3×3 normal equations [s0 s1 s2; s1 s2 s3; s2 s3 s4]·c = t (Cramer).
      const double m[3][3] = {{s[0], s[1], s[2]}, {s[1], s[2], s[3]}, {s[2], s[3], s[4]}};
      auto det3 = [](const double q[3][3]) {
        return q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) -
               q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0]) +
               q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
      };
      const double det = det3(m);
      if (std::abs(det) > 1e-300) {
        double m1[3][3], m2[3][3];
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            m1[r][c] = c == 1 ? t[r] : m[r][c];
            m2[r][c] = c == 2 ? t[r] : m[r][c];
          }
        const double c1 = det3(m1) / det, c2 = det3(m2) / det;
        if (c2 < 0.0) {
          const double vertex = -c1 / (2.0 * c2);
          // A vertex far outside the window is an extrapolation, not a fit.
          if (std::abs(vertex) <= kWindow + 1.0) {
            pos = static_cast<float>(peak + vertex);
            ok = true;
          }
        }
      }
    }
    if (!ok) pos = centre_of_mass(a, peak);
  }
  // The fit works in the bin coordinate, where the hump is a Gaussian whatever the warp.
  return clamp_curvature(layout, layout.curvature_at(pos));
}

void softmax(std::span<const float> logits, std::span<float> probs) {
  ALVINN_CHECK(logits.size() == probs.size() && !logits.empty());
  const float zmax = *std::max_element(logits.begin(), logits.end());
  double sum = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    probs[i] = std::exp(logits[i] - zmax);
    sum += probs[i];
  }
  for (auto& p : probs) p = static_cast<float>(p / sum);
}

}  // namespace alvinn::nets
