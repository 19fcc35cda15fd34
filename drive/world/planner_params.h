#pragma once
// The scripted longitudinal controller's settings (scenario table [planner]): how fast the
// car may take curves, how hard it plans to brake, when it stops for a light and when it
// yields. One set for expert and learner: both get their speed from the same controller.

namespace alvinn::drive {

struct PlannerParams {
  double lateral_accel_mps2 = 2.5;  // [m/s^2] curve speed: v^2 * curvature <= this
  double comfort_decel_mps2 = 2.0;  // [m/s^2] planned braking before curves, limits, stops
  double stop_decel_mps2 = 3.0;     // [m/s^2] stop at amber/red only if this is enough
  double stop_margin_m = 1.0;       // [m] the front bumper stops this far before the line
  double yield_gap_s = 2.0;         // [s] cross only this long before a priority foe arrives
  bool lane_speed_limits = true;    // the lane's speed limit caps the target speed
};

}  // namespace alvinn::drive
