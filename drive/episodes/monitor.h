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
  double body_reach_m = 0;       // [m] the body's outermost point from the lane centre line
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
  // [m] closest bumper-to-bumper gap to a leader in our lane; negative = the bodies overlapped
  // along the lane (a car cutting in beside the ego, or a collision)
  double min_leader_gap_m = 1e9;

  // Infractions in the CARLA leaderboard's sense (docs/SCORING.md), counted by the runner.
  int red_lights = 0;       // the front crossed a stop line while its light was red
  int yield_failures = 0;   // it entered a junction on a yielding connection in front of a foe
                            // with priority (in the junction, or due there within 3 s)
  int missed_turns = 0;     // junctions where the car left the route (an intervention there)
  // Junction turns: crossings of the route where it has a choice (a command window of
  // world/route_commands.h), counted when the front passes the stop line; and of them the
  // ones missed (a missed turn there). Turn success = 1 - missed / turns.
  int junction_turns = 0;
  int missed_junction_turns = 0;
  // Where on the planned path each intervention happened (world/route_commands.h's
  // RoutePlace at the car's centre, windows and lane changes with their tail): in a junction's
  // command window turning / going straight, in a lane change of the path, or lane following
  // on a curve / a straight. They add up to `interventions` (read as 0 from files written
  // before them).
  int interventions_turn = 0;
  int interventions_junction_straight = 0;
  int interventions_lane_change = 0;
  int interventions_curve = 0;
  int interventions_straight_road = 0;
  int off_road = 0;         // times the body started to cross the road's outer edge
  double off_road_m = 0;    // [m] driven with the body across the road's outer edge
  // How the episode ended, as sums so that they add up over episodes.
  int episodes = 0;               // episodes summed here (1 for one episode's metrics)
  int stuck_episodes = 0;         // of them ended `stuck`
  int unfinished_episodes = 0;    // of them ended `stuck` or `time_limit`
  // Traffic vehicles the world removed for standing still too long at the head of a queue
  // (drive::WorldOptions::traffic_patience_s: SUMO's traffic deadlocked on its own).
  int traffic_removed = 0;
  double sum_route_completion = 0;  // [0, episodes] route completion summed over episodes
  // [s] safety-driver time charged at the end of unfinished episodes: the time the car
  // stood still before the end, at least 6 s (one intervention) each.
  double unfinished_charged_s = 0;
  // [m] distance driven when the episode's first intervention happened; < 0: none (the
  // episode is right-censored at distance_m). One episode's field: accumulate() leaves a
  // sum's at -1. Read as -1 from files written before it existed (interventions > 0 then
  // means "not known"; drive/suites/survival.h leaves those episodes out).
  double first_intervention_m = -1;

  double mean_traffic_vehicles() const { return steps ? sum_traffic_vehicles / steps : 0.0; }

  double km() const { return distance_m / 1000.0; }
  double interventions_per_km() const;  // 0 when nothing was driven
  // (1 - (interventions * 6 s + unfinished_charged_s) / elapsed s) * 100, not clamped (can go
  // below 0): PilotNet's formula for episodes that finished; one that got stuck or ran out of
  // time is charged its final stationary time (at least 6 s), so it never reports 100 %.
  double autonomy_pct() const;
  // PilotNet's formula alone, (1 - interventions * 6 s / elapsed s) * 100.
  double pilotnet_autonomy_pct() const;
  // Mean route completion [0, 1] over the episodes summed here (0 when none): the share of
  // the episode's length driven before the end or before the first missed turn.
  double route_completion() const { return episodes ? sum_route_completion / episodes : 0.0; }
  // Share [0, 1] of the junction turns taken correctly; 1 when there were none (check
  // junction_turns before reporting it).
  double turn_success() const {
    return junction_turns ? 1.0 - static_cast<double>(missed_junction_turns) / junction_turns : 1.0;
  }
  // The interventions counted by place (interventions_turn + ... + interventions_straight_road).
  int interventions_by_place() const {
    return interventions_turn + interventions_junction_straight + interventions_lane_change +
           interventions_curve + interventions_straight_road;
  }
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
