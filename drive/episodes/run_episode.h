#pragma once
// One episode: start SUMO on a (built) scenario, drive the ego with a Policy through the
// kinematic bicycle and the IDM speed controller, judge every step with the Monitor, reset
// the car on interventions, and return the metrics (and optionally the trajectory).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "drive/drivers/expert.h"
#include "drive/episodes/monitor.h"
#include "drive/camera/observation.h"
#include "drive/drivers/policy.h"
#include "drive/world/scenario.h"
#include "drive/episodes/vehicle.h"

namespace alvinn::drive {

class World;

// Everything a dataset recorder needs about one control step. Pointers are valid only during
// the callback. The pose is the one the frame was taken at and the actions were chosen at.
struct StepRecord {
  std::int64_t step = 0;
  double time_s = 0;                                // [s] since the episode started
  const Frame* frame = nullptr;                     // empty frame when the episode has no camera
  double expert_curvature_per_m = 0;                // [1/m] the expert's label (always computed)
  double driver_curvature_per_m = 0;                // [1/m] what the driver chose (before noise)
  double applied_curvature_per_m = 0;               // [1/m] what reached the wheels (noise, limits)
  const std::vector<float>* activations = nullptr;  // the driver's output units (may be empty)
  Driver who = Driver::kExpert;
  EgoPose ego;                   // rear axle, [m], [rad], [m/s]
  double lateral_offset_m = 0;   // [m] of the car centre, positive = left
  double heading_error_rad = 0;  // [rad]
  bool intervention = false;     // this step ended in an intervention (car was reset)
  bool collision = false;
  const World* world = nullptr;  // for recovery views (shifted/rotated cameras)
  const Path* route = nullptr;
};

// Called once per step; may throw to abort the episode.
using StepObserver = std::function<void(const StepRecord&)>;

// One row of the ego trajectory.
struct TrajectoryPoint {
  double time_s, x_m, y_m, heading_rad, speed_mps;
  double curvature_per_m;  // applied
  double expert_curvature_per_m;
  double lateral_offset_m;
  Driver who;
  bool intervention;
};

struct EpisodeOptions {
  std::uint64_t seed = 1;         // SUMO, traffic, noise and the policy's reset()
  FrameSource* camera = nullptr;  // nullptr: observations carry an empty frame
  StepObserver observer;          // optional
  double noise_std_per_m = 0;     // [1/m] steering noise (Ornstein-Uhlenbeck, diagnostic)
  double noise_tau_s = 1.0;       // [s] its correlation time
  double length_m = -1;           // [m] overrides the scenario's episode length when >= 0
  double length_s = -1;           // [s] likewise
  int traffic_vehicles = -1;      // overrides the scenario's traffic count when >= 0
  bool keep_trajectory = false;
  VehicleParams vehicle;
  ExpertParams expert;
};

struct EpisodeResult {
  EpisodeMetrics metrics;
  std::string end_reason;                   // "distance", "time", "route_end", "time_limit"
  std::string policy;                       // Policy::name()
  std::vector<TrajectoryPoint> trajectory;  // when keep_trajectory
  double route_length_m = 0;                // [m] of the ego route's centre line
};

// Runs one episode in this process (it starts and closes a World; no other World may exist).
// The scenario must have been through build_network(). Throws alvinn::Error on bad input
// (e.g. an ego route that is not in the network); failures of the driver are metrics.
EpisodeResult run_episode(const Scenario& scenario, Policy& policy, const EpisodeOptions& options);

}  // namespace alvinn::drive
