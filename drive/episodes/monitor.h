#pragma once
// The monitor: signed lateral offset, heading error, lane departures, collisions (our own
// footprint check: SUMO does not report the ego's collisions) and interventions; plus the
// PilotNet-style episode metrics.

#include <cstdint>
#include <string>
#include <vector>

#include "drive/world/path.h"
#include "drive/world/world_types.h"

namespace alvinn::drive {

// An oriented rectangle (a vehicle's footprint).
struct Box {
  Vec2 centre;             // [m]
  double heading_rad = 0;  // [rad] direction of the length axis
  double length_m = 0, width_m = 0;
};

// True if the two rectangles overlap (separating-axis test).
bool boxes_overlap(const Box& a, const Box& b);

// The intervention rule (PilotNet's by default).
struct InterventionRule {
  double max_offset_m = 1.0;  // [m] |lateral offset of the car's centre| beyond this
  bool on_collision = true;   // a (new) collision is an intervention too
};

// What the monitor found after one step.
struct Assessment {
  double lateral_offset_m = 0;   // [m] of the car's centre, positive = left of centre
  double heading_error_rad = 0;  // [rad] car heading minus lane heading, positive = left
  bool lane_departure = false;   // the car's body started to cross a lane edge this step
  bool collision = false;        // a new contact with some vehicle began this step
  bool intervention = false;     // the safety driver takes over (and resets the car)
};

// Per-episode counters and the metrics derived from them.
struct EpisodeMetrics {
  double distance_m = 0;  // [m] driven
  double elapsed_s = 0;   // [s] driven
  int interventions = 0;
  int collisions = 0;
  int lane_departures = 0;
  double sum_abs_offset_m = 0;  // [m] over steps, for the mean
  double max_abs_offset_m = 0;  // [m]
  std::int64_t steps = 0;
  std::int64_t expert_steps = 0;    // steps driven by the expert
  double sum_traffic_vehicles = 0;  // traffic vehicles present, summed over steps
  double min_leader_gap_m = 1e9;    // [m] closest bumper-to-bumper gap to a leader in our lane

  double mean_traffic_vehicles() const { return steps ? sum_traffic_vehicles / steps : 0.0; }

  double km() const { return distance_m / 1000.0; }
  double interventions_per_km() const;  // 0 when nothing was driven
  // PilotNet: (1 - interventions * 6 s / elapsed s) * 100; not clamped (can go below 0).
  double autonomy_pct() const;
  double mean_abs_offset_m() const { return steps ? sum_abs_offset_m / steps : 0.0; }
};

// Judges each step. Keeps the contacts of the previous step so that one long contact counts
// as one collision. Reuses its buffers (no allocation after the first steps).
class Monitor {
 public:
  explicit Monitor(InterventionRule rule) : rule_(rule) {}
  // `ego` is the ego footprint, `proj` its centre projected on the route, `half_lane_m` the
  // lane half-width there. Updates `m` (offsets, departures, collisions, interventions).
  Assessment assess(const Box& ego, const PathProjection& proj, double half_lane_m,
                    const std::vector<VehicleState>& traffic, EpisodeMetrics& m);
  // Forget contacts (after the car was reset).
  void clear_contacts() { contacts_.clear(); }

 private:
  InterventionRule rule_;
  bool was_departed_ = false;
  std::vector<std::string> contacts_, now_;
};

}  // namespace alvinn::drive
