#pragma once
// The ego car's own dynamics: a kinematic bicycle steered by curvature (with curvature and
// curvature-rate limits) and an IDM-like longitudinal controller driven by the leader gap.

#include "drive/world/world_types.h"

namespace alvinn::drive {

// Dimensions and limits of the ego car. The pose reference is the rear-axle centre.
struct VehicleParams {
  double wheelbase_m = 2.7;             // [m]
  double length_m = 4.5;                // [m] bumper to bumper
  double width_m = 1.8;                 // [m]
  double rear_overhang_m = 0.9;         // [m] rear bumper to rear axle
  double max_curvature_per_m = 0.2;     // [1/m] |curvature| limit (5 m radius)
  double max_curvature_rate = 0.3;      // [1/(m*s)] how fast the curvature can change
  double max_accel_mps2 = 2.0;          // [m/s^2]
  double comfort_decel_mps2 = 2.5;      // [m/s^2] IDM's b
  double max_decel_mps2 = 8.0;          // [m/s^2] emergency braking limit
  double max_lateral_accel_mps2 = 2.5;  // [m/s^2] curve speed limit v^2*kappa <= this
  double min_gap_m = 3.0;               // [m] IDM s0 (standstill gap)
  double time_headway_s = 1.5;          // [s] IDM T

  // Distance from the rear axle to the geometric centre / front bumper [m].
  double centre_offset_m() const { return length_m / 2 - rear_overhang_m; }
  double front_offset_m() const { return length_m - rear_overhang_m; }
};

// The car's state: pose at the rear axle plus the curvature it currently steers.
struct VehicleState2D {
  EgoPose pose;
  double curvature_per_m = 0;  // [1/m] applied curvature, positive = turning left
};

// Advances `state` by dt_s with the commanded curvature (clamped to the limits, its change
// limited by the rate) and acceleration [m/s^2] (clamped; speed never below 0). Exact
// integration along a circular arc.
void step_bicycle(const VehicleParams& p, double curvature_cmd_per_m, double accel_mps2,
                  double dt_s, VehicleState2D& state);

// IDM acceleration [m/s^2] for speed v towards target speed v0, with a leader `gap_m`
// ahead (bumper to bumper; +inf when none) driving at `leader_speed_mps`. Clamped to
// [-max_decel, max_accel].
double idm_accel(const VehicleParams& p, double v_mps, double v0_mps, double gap_m,
                 double leader_speed_mps);

// Centre and front bumper of the car in world coordinates [m].
Vec2 vehicle_centre(const VehicleParams& p, const EgoPose& pose);
Vec2 vehicle_front(const VehicleParams& p, const EgoPose& pose);

}  // namespace alvinn::drive
