#pragma once
// A polyline with arc length: the centre line the ego follows (its route's lanes joined
// end to end), with projection of points onto it. Pure geometry, no SUMO.

#include <cstddef>
#include <vector>

#include "drive/world/world_types.h"

namespace alvinn::drive {

// Where a point lies relative to a Path.
struct PathProjection {
  double s_m = 0;           // [m] arc length of the closest point
  double lateral_m = 0;     // [m] signed distance, positive = left of the driving direction
  double heading_rad = 0;   // [rad] direction of the path at s
  std::size_t segment = 0;  // index of the closest segment (a hint for the next search)
  Vec2 point;               // closest point on the path [m]
};

// An immutable polyline with cumulative arc length and a lane width per vertex. Copies are
// cheap enough to hand to each episode; nothing allocates after construction.
class Path {
 public:
  Path() = default;
  // `points` in driving order (near-duplicate points are dropped); `widths_m` one per point
  // (or empty: 3.2 m everywhere). Needs at least two distinct points, else ALVINN_CHECK fails.
  Path(std::vector<Vec2> points, std::vector<double> widths_m);

  double length_m() const { return s_.empty() ? 0.0 : s_.back(); }
  const std::vector<Vec2>& points() const { return points_; }
  bool empty() const { return points_.size() < 2; }

  // Closest point over the whole path (used at start and after a reset).
  PathProjection project(Vec2 p) const;
  // Closest point among segments within `window_m` of arc length around `hint`'s segment;
  // O(window) per call, for the per-step monitor and expert.
  PathProjection project_near(Vec2 p, const PathProjection& hint, double window_m) const;

  // Point, heading [rad] and lane width [m] at arc length s (clamped to [0, length]). The
  // heading blends neighbouring segments around each vertex, so a polygonal curve (SUMO's
  // lane shapes) has a continuous heading.
  Vec2 point_at(double s_m) const;
  double heading_at(double s_m) const;
  double width_at(double s_m) const;
  // Largest |curvature| [1/m] of the path between s0 and s1 (from heading changes over the
  // vertices, smoothed over ~10 m so short segments do not produce spikes).
  double max_curvature(double s0_m, double s1_m) const;

 private:
  std::size_t segment_at(double s_m) const;
  PathProjection project_segment(Vec2 p, std::size_t i) const;
  double segment_heading(std::size_t i) const;

  std::vector<Vec2> points_;
  std::vector<double> s_;          // cumulative arc length per point [m]
  std::vector<double> widths_;     // [m] per point
  std::vector<double> curvature_;  // [1/m] smoothed |curvature| per point
};

// Wraps an angle into (-pi, pi].
double wrap_angle(double a_rad);

}  // namespace alvinn::drive
