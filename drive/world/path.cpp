#include "drive/world/path.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace alvinn::drive {

double wrap_angle(double a) {
  constexpr double kTwoPi = 2 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, kTwoPi);
  if (a <= 0) a += kTwoPi;
  return a - std::numbers::pi;
}

Path::Path(std::vector<Vec2> points, std::vector<double> widths_m) {
  ALVINN_CHECK(widths_m.empty() || widths_m.size() == points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double w = widths_m.empty() ? 3.2 : widths_m[i];
    if (!points_.empty() &&
        std::hypot(points[i].x - points_.back().x, points[i].y - points_.back().y) < 1e-3) {
      continue;
    }
    points_.push_back(points[i]);
    widths_.push_back(w);
  }
  ALVINN_CHECK_MSG(points_.size() >= 2, "a path needs two distinct points");
  s_.resize(points_.size());
  s_[0] = 0;
  for (std::size_t i = 1; i < points_.size(); ++i) {
    s_[i] =
        s_[i - 1] + std::hypot(points_[i].x - points_[i - 1].x, points_[i].y - points_[i - 1].y);
  }
  // Curvature: heading change over a window of about +-5 m around each vertex.
  curvature_.assign(points_.size(), 0.0);
  constexpr double kHalfWindow = 5.0;  // [m]
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const double s0 = std::max(0.0, s_[i] - kHalfWindow),
                 s1 = std::min(length_m(), s_[i] + kHalfWindow);
    if (s1 - s0 < 1.0) continue;
    curvature_[i] = std::abs(wrap_angle(heading_at(s1) - heading_at(s0))) / (s1 - s0);
  }
}

std::size_t Path::segment_at(double s) const {
  const auto it = std::upper_bound(s_.begin(), s_.end(), s);
  std::size_t i = it == s_.begin() ? 0 : static_cast<std::size_t>(it - s_.begin()) - 1;
  return std::min(i, points_.size() - 2);
}

Vec2 Path::point_at(double s) const {
  s = std::clamp(s, 0.0, length_m());
  const std::size_t i = segment_at(s);
  const double len = s_[i + 1] - s_[i];
  const double t = len > 0 ? (s - s_[i]) / len : 0.0;
  return {points_[i].x + t * (points_[i + 1].x - points_[i].x),
          points_[i].y + t * (points_[i + 1].y - points_[i].y)};
}

double Path::segment_heading(std::size_t i) const {
  return std::atan2(points_[i + 1].y - points_[i].y, points_[i + 1].x - points_[i].x);
}

double Path::heading_at(double s) const {
  s = std::clamp(s, 0.0, length_m());
  const std::size_t i = segment_at(s);
  const double len = s_[i + 1] - s_[i];
  const double t = len > 0 ? (s - s_[i]) / len : 0.5;
  const double h = segment_heading(i);
  // Blend with the previous segment in the first half, the next one in the second half:
  // the heading equals the mean of both at a vertex and the segment's own at its middle.
  if (t < 0.5 && i > 0) return h + (0.5 - t) * wrap_angle(segment_heading(i - 1) - h);
  if (t > 0.5 && i + 2 < points_.size())
    return h + (t - 0.5) * wrap_angle(segment_heading(i + 1) - h);
  return h;
}

double Path::width_at(double s) const {
  const std::size_t i = segment_at(std::clamp(s, 0.0, length_m()));
  return std::min(widths_[i], widths_[i + 1]);
}

double Path::max_curvature(double s0, double s1) const {
  double best = 0;
  for (std::size_t i = segment_at(std::max(0.0, s0)); i < points_.size() && s_[i] <= s1; ++i) {
    best = std::max(best, curvature_[i]);
  }
  return best;
}

PathProjection Path::project_segment(Vec2 p, std::size_t i) const {
  const Vec2 a = points_[i], b = points_[i + 1];
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  PathProjection r;
  r.point = {a.x + t * dx, a.y + t * dy};
  r.segment = i;
  r.s_m = s_[i] + t * (s_[i + 1] - s_[i]);
  r.heading_rad = 0;  // filled in by the callers from heading_at(s)
  const double ex = p.x - r.point.x, ey = p.y - r.point.y;
  const double dist = std::hypot(ex, ey);
  // Sign from the cross product of the direction with the offset: left is positive.
  const double cross = dx * ey - dy * ex;
  r.lateral_m = cross >= 0 ? dist : -dist;
  return r;
}

PathProjection Path::project(Vec2 p) const {
  PathProjection best = project_segment(p, 0);
  for (std::size_t i = 1; i + 1 < points_.size(); ++i) {
    const PathProjection r = project_segment(p, i);
    if (std::abs(r.lateral_m) < std::abs(best.lateral_m)) best = r;
  }
  best.heading_rad = heading_at(best.s_m);
  return best;
}

PathProjection Path::project_near(Vec2 p, const PathProjection& hint, double window_m) const {
  std::size_t lo = hint.segment, hi = hint.segment;
  while (lo > 0 && s_[hint.segment] - s_[lo] < window_m) --lo;
  while (hi + 2 < points_.size() && s_[hi + 1] - s_[hint.segment + 1] < window_m) ++hi;
  PathProjection best = project_segment(p, lo);
  for (std::size_t i = lo + 1; i <= hi; ++i) {
    const PathProjection r = project_segment(p, i);
    if (std::abs(r.lateral_m) < std::abs(best.lateral_m)) best = r;
  }
  best.heading_rad = heading_at(best.s_m);
  return best;
}

}  // namespace alvinn::drive
