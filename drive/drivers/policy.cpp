#include "drive/drivers/policy.h"

#include <cstdio>

#include "common/error.h"

namespace alvinn::drive {

const char* driver_name(Driver d) { return d == Driver::kExpert ? "expert" : "learner"; }

BetaMixture::BetaMixture(Policy& expert, Policy& learner, double beta, std::uint64_t seed)
    : expert_(expert), learner_(learner), beta_(beta), rng_(seed) {
  ALVINN_CHECK(beta >= 0 && beta <= 1);
}

Action BetaMixture::act(const Observation& obs, const PolicyContext& ctx) {
  Action e = expert_.act(obs, ctx);
  Action l = learner_.act(obs, ctx);
  last_expert_ = e.curvature_per_m;
  // Always draw, so the sequence of choices depends only on the seed and the step count.
  const bool expert_drives = std::uniform_real_distribution<double>(0, 1)(rng_) < beta_;
  Action out = expert_drives ? std::move(e) : std::move(l);
  out.who = expert_drives ? Driver::kExpert : Driver::kLearner;
  return out;
}

void BetaMixture::reset(std::uint64_t seed) {
  rng_.seed(seed);
  expert_.reset(seed);
  learner_.reset(seed);
}

std::string BetaMixture::name() const {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", beta_);
  return "mix(beta=" + std::string(buf) + ", " + expert_.name() + ", " + learner_.name() + ")";
}

}  // namespace alvinn::drive
