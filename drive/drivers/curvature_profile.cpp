#include "drive/drivers/curvature_profile.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace alvinn::drive {

CurvatureProfile::CurvatureProfile(const Path& path, double half_window_m)
    : half_m_(half_window_m) {
  ALVINN_CHECK(half_window_m > 0);
  const std::vector<Vec2>& p = path.points();
  if (p.size() < 3) return;
  double s = std::hypot(p[1].x - p[0].x, p[1].y - p[0].y);
  double sum = 0;
  s_.reserve(p.size() - 2);
  cum_.reserve(p.size() - 2);
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const double h0 = std::atan2(p[i].y - p[i - 1].y, p[i].x - p[i - 1].x);
    const double h1 = std::atan2(p[i + 1].y - p[i].y, p[i + 1].x - p[i].x);
    sum += wrap_angle(h1 - h0);
    s_.push_back(s);
    cum_.push_back(sum);
    s += std::hypot(p[i + 1].x - p[i].x, p[i + 1].y - p[i].y);
  }
}

double CurvatureProfile::at(double s) const {
  if (s_.empty()) return 0;
  // Turns at vertices in (s - h, s + h].
  auto cum_before = [&](double x) {
    const auto it = std::upper_bound(s_.begin(), s_.end(), x);
    return it == s_.begin() ? 0.0 : cum_[static_cast<std::size_t>(it - s_.begin()) - 1];
  };
  const double turn = cum_before(s + half_m_) - cum_before(s - half_m_);
  return std::abs(turn) / (2 * half_m_);
}

double CurvatureProfile::max_between(double s0, double s1, double step) const {
  double best = 0;
  for (double s = s0; s <= s1; s += step) best = std::max(best, at(s));
  return std::max(best, at(s1));
}

}  // namespace alvinn::drive
