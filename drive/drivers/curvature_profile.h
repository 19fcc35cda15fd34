#pragma once
// The curvature a car must drive along a Path, from the turning angles at its vertices: at
// arc length s, the signed sum of the turns within s +- half_window divided by the window.
// A lane shape's smooth arc gives its own curvature; a sharp corner (two lane shapes joined
// across a junction) counts as a turn of the window's length, the tightest a car can make
// of it. Built once per path; queries are O(log n + vertices in the window).

#include <cstddef>
#include <vector>

#include "drive/world/path.h"

namespace alvinn::drive {

class CurvatureProfile {
 public:
  CurvatureProfile() = default;
  // `half_window_m` [m] > 0.
  explicit CurvatureProfile(const Path& path, double half_window_m = 4.0);

  // [1/m] |curvature| at arc length s (0 past either end).
  double at(double s_m) const;
  // [1/m] the largest at() over [s0, s1], sampled every `step_m`.
  double max_between(double s0_m, double s1_m, double step_m = 1.0) const;
  bool empty() const { return s_.empty(); }
  // [m] the half window: at() sees a turn this far before it reaches it.
  double half_window_m() const { return half_m_; }

 private:
  double half_m_ = 4.0;
  std::vector<double> s_;       // [m] arc length of each inner vertex
  std::vector<double> cum_;     // [rad] signed turn summed over vertices 0..i (inclusive)
};

}  // namespace alvinn::drive
