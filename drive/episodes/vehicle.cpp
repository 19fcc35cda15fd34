#include "drive/episodes/vehicle.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace alvinn::drive {

void step_bicycle(const VehicleParams& p, double curvature_cmd, double accel, double dt,
                  VehicleState2D& st) {
  const double max_change = p.max_curvature_rate * dt;
  double k = std::clamp(curvature_cmd, -p.max_curvature_per_m, p.max_curvature_per_m);
  k = std::clamp(k, st.curvature_per_m - max_change, st.curvature_per_m + max_change);
  st.curvature_per_m = k;

  const double a = std::clamp(accel, -p.max_decel_mps2, p.max_accel_mps2);
  double v0 = st.pose.speed_mps;
  double v1 = std::max(0.0, v0 + a * dt);
  const double ds = 0.5 * (v0 + v1) * dt;  // distance along the arc [m]
  const double h0 = st.pose.heading_rad;
  if (std::abs(k) < 1e-9) {
    st.pose.x += ds * std::cos(h0);
    st.pose.y += ds * std::sin(h0);
  } else {
    const double h1 = h0 + k * ds;
    st.pose.x += (std::sin(h1) - std::sin(h0)) / k;
    st.pose.y += (std::cos(h0) - std::cos(h1)) / k;
    st.pose.heading_rad = std::remainder(h1, 2 * M_PI);
  }
  st.pose.speed_mps = v1;
}

double idm_accel(const VehicleParams& p, double v, double v0, double gap, double vl) {
  v0 = std::max(v0, 0.1);
  double a = p.max_accel_mps2 * (1.0 - std::pow(v / v0, 4));
  if (std::isfinite(gap)) {
    const double dv = v - vl;
    const double s_star =
        p.min_gap_m +
        std::max(0.0, v * p.time_headway_s +
                          v * dv / (2 * std::sqrt(p.max_accel_mps2 * p.comfort_decel_mps2)));
    const double g = std::max(gap, 0.1);
    a -= p.max_accel_mps2 * (s_star / g) * (s_star / g);
  }
  return std::clamp(a, -p.max_decel_mps2, p.max_accel_mps2);
}

Vec2 vehicle_centre(const VehicleParams& p, const EgoPose& e) {
  return {e.x + p.centre_offset_m() * std::cos(e.heading_rad),
          e.y + p.centre_offset_m() * std::sin(e.heading_rad)};
}

Vec2 vehicle_front(const VehicleParams& p, const EgoPose& e) {
  return {e.x + p.front_offset_m() * std::cos(e.heading_rad),
          e.y + p.front_offset_m() * std::sin(e.heading_rad)};
}

}  // namespace alvinn::drive
