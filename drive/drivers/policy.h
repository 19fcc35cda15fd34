#pragma once
// Policies: anything that drives maps an Observation (and, for the expert, the true state
// in the PolicyContext) to a steering curvature. The expert, a network, and DAgger's
// beta-mixture of the two are all Policies.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "drive/camera/observation.h"
#include "drive/world/path.h"
#include "drive/world/world_types.h"

namespace alvinn::drive {

class World;
class CurvatureProfile;

// Who produced an action.
enum class Driver : std::uint8_t { kExpert = 0, kLearner = 1 };

// "expert" / "learner".
const char* driver_name(Driver d);

// One policy decision.
struct Action {
  double curvature_per_m = 0;      // [1/m] positive turns left
  std::vector<float> activations;  // optional per-bin output (network policies), for displays
  Driver who = Driver::kLearner;
};

// The true state at one step, which only the expert may look at (a learner must use the
// Observation). Pointers are owned by the episode loop and valid during act().
struct PolicyContext {
  const World* world = nullptr;              // may be null in unit tests
  const EgoPose* ego = nullptr;              // rear-axle pose
  const Path* route = nullptr;               // the route's lane centre line
  const PathProjection* on_route = nullptr;  // the rear axle projected on the route
  double dt_s = 0.1;                         // [s] control period
  std::uint64_t step = 0;                    // step index in the episode
  const CurvatureProfile* curvature = nullptr;  // the route's curvature (may be null)
  // The route's edges in driving order, and the index of the one the car is on (its last
  // known): with `world`, what the expert re-plans from after a missed turn (may be null).
  const std::vector<std::string>* route_edges = nullptr;
  std::size_t route_leg = 0;
};

// Maps an observation to an action. Implementations may keep state across steps; reset()
// is called at the start of each episode with its seed.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual Action act(const Observation& obs, const PolicyContext& ctx) = 0;
  virtual void reset(std::uint64_t /*seed*/) {}
  // Short name for logs and stats ("expert", "mlp:model.bin", ...).
  virtual std::string name() const = 0;
};

// DAgger's mixture: each step the expert drives with probability beta, else the learner;
// the choice is drawn from its own generator seeded by reset(seed). Both are evaluated every
// step, so last_expert_curvature() is always the expert's label. Does not own the policies.
class BetaMixture : public Policy {
 public:
  BetaMixture(Policy& expert, Policy& learner, double beta, std::uint64_t seed);
  Action act(const Observation& obs, const PolicyContext& ctx) override;
  void reset(std::uint64_t seed) override;
  std::string name() const override;
  // [1/m] what the expert chose at the last act().
  double last_expert_curvature() const { return last_expert_; }
  double beta() const { return beta_; }

 private:
  Policy& expert_;
  Policy& learner_;
  double beta_;
  std::mt19937_64 rng_;
  double last_expert_ = 0;
};

}  // namespace alvinn::drive
