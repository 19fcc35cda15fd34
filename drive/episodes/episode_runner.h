#pragma once
// One episode, stepped from outside: begin(), then each control step
//   sense()  → the observation (camera frame, time, speed), the expert's label for this
//              state, the lateral offset and heading error the frame was taken at;
//   act()    ← the driver's choice: a policy's Action, or a bare curvature [1/m];
//   advance()  the action hook perturbs the command, the scripted speed controller picks the
//              acceleration (the SpeedPlanner: lane limits, curves ahead, lights, right of
//              way; IDM to the leader; the same whoever steers), the kinematic bicycle
//              integrates, the ego is placed in SUMO and SUMO steps;
//   judge()  → the monitor's verdict on the new pose (departure, collision, intervention);
//              an intervention puts the car back on the lane centre; observers see the step;
// until done(); then result(). run_episode (run_episode.h) is this loop with a Policy; the
// command line, DAgger, the suites and a Python environment drive the same runner.

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "drive/camera/observation.h"
#include "drive/drivers/curvature_profile.h"
#include "drive/drivers/expert.h"
#include "drive/drivers/policy.h"
#include "drive/drivers/speed_planner.h"
#include "drive/episodes/monitor.h"
#include "drive/episodes/vehicle.h"
#include "drive/world/path.h"
#include "drive/world/route_commands.h"
#include "drive/world/route_lanes.h"
#include "drive/world/scenario.h"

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
  std::uint8_t infractions = 0;  // bits datasets::kInfraction* that began at this step
  std::uint8_t command = 0;      // the route command the driver was given (RouteCommand)
  const World* world = nullptr;  // for recovery views (shifted/rotated cameras)
  const Path* route = nullptr;
};

// Called once per judged step; may throw to abort the episode (fault injection, recorders).
using StepObserver = std::function<void(const StepRecord&)>;

// Changes the driver's curvature command before it reaches the wheels (e.g. steering
// noise). Not owned by the runner; one per episode.
class ActionHook {
 public:
  virtual ~ActionHook() = default;
  // The curvature [1/m] that goes to the wheels for the driver's `curvature_per_m`, at a
  // control period of `dt_s`.
  virtual double perturb(double curvature_per_m, double dt_s) = 0;
  // Called after an intervention put the car back on the lane centre.
  virtual void on_reset() {}
};

// One row of the ego trajectory.
struct TrajectoryPoint {
  double time_s, x_m, y_m, heading_rad, speed_mps;
  double curvature_per_m;  // applied
  double expert_curvature_per_m;
  double lateral_offset_m;
  Driver who;
  bool intervention;
};

// How to run one episode.
struct EpisodeOptions {
  std::uint64_t seed = 1;             // SUMO, traffic, hooks' noise and the policy's reset()
  FrameSource* camera = nullptr;      // nullptr: observations carry an empty frame (not owned)
  StepObserver observer;              // optional, called after each judged step
  ActionHook* action_hook = nullptr;  // optional (not owned)
  double length_m = -1;               // [m] overrides the scenario's episode length when >= 0
  double length_s = -1;               // [s] likewise
  int traffic_vehicles = -1;          // overrides the scenario's traffic count when >= 0
  double stuck_s = -1;                // [s] overrides the scenario's episode.stuck_s when >= 0
  bool keep_trajectory = false;       // EpisodeResult::trajectory
  VehicleParams vehicle;
  ExpertParams expert;
};

// What an episode produced.
struct EpisodeResult {
  EpisodeMetrics metrics;
  std::string end_reason;  // "distance", "time", "route_end", "time_limit", "stuck"
  std::string end_detail;  // why, in words, when it did not finish ("" otherwise)
  // Each infraction as one line: "t 12.3 s, s 250 m: red light at lane 'a_0' -> 'b_0'".
  std::vector<std::string> infractions;
  std::string policy;                       // Policy::name() (set by whoever drove)
  std::vector<TrajectoryPoint> trajectory;  // when keep_trajectory
  double route_length_m = 0;                // [m] of the ego route's centre line
};

// What sense() gives for the current step.
struct Sensed {
  Observation observation;            // what a learner may see
  double expert_curvature_per_m = 0;  // [1/m] the expert's label for this state
  double lateral_offset_m = 0;        // [m] of the car centre, positive = left
  double heading_error_rad = 0;       // [rad] car heading minus lane heading
  EgoPose ego;                        // the pose the frame was taken at (rear axle)
  std::int64_t step = 0;              // index of this control step
};

// Runs one episode in this process: owns its World (one per process; no other may exist).
// The scenario must have been through convert_network(). Calls must follow the order of the
// header comment (ALVINN_CHECK otherwise). Not thread-safe.
class EpisodeRunner {
 public:
  // Keeps `scenario` and `options` (which must outlive the runner); starts nothing yet.
  EpisodeRunner(const Scenario& scenario, const EpisodeOptions& options);
  ~EpisodeRunner();
  EpisodeRunner(const EpisodeRunner&) = delete;
  EpisodeRunner& operator=(const EpisodeRunner&) = delete;

  // Starts SUMO, picks the ego route, inserts the ego and the traffic and takes the first
  // SUMO step. Throws alvinn::Error on bad input (a route not in the network, a network
  // SUMO refuses).
  void begin();
  // True when the episode has ended (distance, time, time limit, end of route, or stuck: the
  // ego has not moved 0.5 m for episode.stuck_s); see end_reason(). Checked before each
  // step; sense() checks it too.
  bool done();
  // "distance", "time", "time_limit", "route_end" or "stuck" once done(), else "".
  const std::string& end_reason() const { return end_reason_; }

  // Renders the frame (when there is a camera) and labels the state with the expert.
  const Sensed& sense();
  // The true state a policy (the expert) may look at during this step; valid after sense().
  const PolicyContext& context() const { return context_; }
  // The driver's decision for this step: a policy's Action (moved in), or a curvature
  // [1/m] that the caller chose itself (who drove: the learner).
  void act(Action action);
  void act(double curvature_per_m);
  // Integrates the vehicle with the (perturbed) command and the speed controller's
  // acceleration, places the ego in SUMO and steps SUMO.
  void advance();
  // Judges the new pose against the traffic of the same instant (and the junction it enters:
  // red lights, right of way, missed turns, off-road), resets the car after an
  // intervention, tells the observers, and returns the verdict.
  const Assessment& judge();

  // The metrics so far (all of them once done()).
  const EpisodeMetrics& metrics() const { return result_.metrics; }
  // [m] of the ego route's centre line; valid after begin().
  double route_length_m() const { return result_.route_length_m; }
  // The world of this episode (valid after begin()).
  const World& world() const;
  // The route commands along the ego's route (valid after begin()).
  const RouteCommands& commands() const { return commands_; }
  // The speed plan of the last advance() (why the car went as fast as it did).
  const SpeedPlan& speed_plan() const { return plan_; }
  // The episode's result (metrics, end reason, trajectory); `policy` is left empty.
  EpisodeResult result() const { return result_; }

 private:
  enum class Phase { kNew, kBetween, kReady, kSensed, kActed, kAdvanced, kEnded };

  void judge_junctions(double t_s);
  void judge_off_road(double t_s, double step_m);
  void note_infraction(double t_s, const std::string& what);
  void finish(double t_s);
  std::string stuck_detail(double t_s) const;

  const Scenario& scenario_;
  const EpisodeOptions& options_;
  Phase phase_ = Phase::kNew;
  std::unique_ptr<World> world_;
  Path path_;
  std::vector<std::string> route_edges_;  // the edges path_ runs on (the expert re-plans from)
  RouteLanes route_lanes_;      // the lanes path_ runs on (speed limits, junction links)
  CurvatureProfile curvature_;  // of path_
  RouteCommands commands_;      // the navigator's commands along path_
  Expert expert_;
  SpeedPlanner planner_;
  std::unique_ptr<JunctionOracle> junctions_;  // SUMO's link states for the planner
  SpeedPlan plan_;                             // the last step's speed plan
  Monitor monitor_;
  double length_m_ = 0, length_s_ = 0, time_limit_s_ = 0;  // [m], [s], [s]
  double dt_s_ = 0, t0_s_ = 0;                             // [s]
  VehicleState2D car_;
  PathProjection rear_proj_, centre_proj_;
  std::int64_t step_ = 0;
  Sensed sensed_;
  PolicyContext context_;
  Action action_;
  double speed_before_mps_ = 0;  // [m/s] at the start of the step (for the distance)
  Assessment assessment_;
  std::string end_reason_;
  EpisodeResult result_;

  // Infraction checks along the route.
  std::size_t next_crossing_ = 0;     // the first junction whose stop line is still ahead
  std::size_t leg_ = 0;               // the route leg the car is on (a search hint)
  std::vector<char> crossing_missed_;  // per junction: the car already left the route there
  // Per junction: 1 when the route has a choice there (a command), 2 once counted as a turn.
  std::vector<char> crossing_turn_;
  bool off_road_now_ = false;
  std::uint8_t step_infractions_ = 0;  // bits datasets::kInfraction* of this step
  double first_missed_m_ = -1, first_missed_s_ = -1;  // [m], [s] at the first missed turn
  // Stuck detection: where the car was when it last moved 0.5 m, and when.
  double stuck_s_ = 0;  // [s] 0 = never
  Vec2 anchor_;
  double anchor_t_s_ = 0;
  // The leader of the last speed decision (for the stuck message).
  std::string leader_id_;
  double leader_gap_m_ = 0, leader_speed_mps_ = 0;
};

// Ornstein-Uhlenbeck steering noise (a diagnostic for how a driver recovers): a correlated
// process of standard deviation `std_per_m` [1/m] and correlation time `tau_s` [s] added
// to the command, seeded by `seed`, zero again after each intervention.
class SteeringNoise final : public ActionHook {
 public:
  SteeringNoise(double std_per_m, double tau_s, std::uint64_t seed);
  double perturb(double curvature_per_m, double dt_s) override;
  void on_reset() override { noise_ = 0; }

 private:
  double std_per_m_, tau_s_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  double noise_ = 0;  // [1/m]
};

}  // namespace alvinn::drive
