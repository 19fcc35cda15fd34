#pragma once
// Optimisers over a network's flat parameter vector: SGD with momentum and Adam, with
// weight decay, and the learning-rate schedules.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace alvinn::nets {

enum class OptimizerKind { kSgd, kAdam };
enum class LrSchedule { kConstant, kStep, kCosine };

// Optimiser settings (validated by validate_optimizer_config).
struct OptimizerConfig {
  OptimizerKind kind = OptimizerKind::kAdam;
  float learning_rate = 1e-3f;                          // base rate (per step)
  float momentum = 0.9f;                                // SGD momentum in [0, 1)
  float beta1 = 0.9f, beta2 = 0.999f, epsilon = 1e-8f;  // Adam
  // L2 weight decay: added to the gradient for SGD; decoupled (AdamW) for Adam.
  float weight_decay = 0.0f;
  LrSchedule schedule = LrSchedule::kConstant;
  int step_epochs = 10;  // kStep: multiply by step_gamma every step_epochs epochs
  float step_gamma = 0.1f;
  int total_epochs = 1;  // kCosine: decays to 0 over this many epochs
};

// Every problem of a config, one sentence each (empty when valid).
std::vector<std::string> validate_optimizer_config(const OptimizerConfig& c);

// Learning rate of epoch (0-based) under the schedule.
float scheduled_learning_rate(const OptimizerConfig& c, int epoch);

// Keeps the optimiser state (momentum / Adam moments) for one parameter vector of fixed
// size; step() updates the parameters in place. Allocates only at construction.
class Optimizer {
 public:
  Optimizer(const OptimizerConfig& config, std::size_t param_count);
  // One update with learning rate lr. params and grads have param_count floats.
  void step(std::span<float> params, std::span<const float> grads, float lr);
  // The same update in pieces, for threads that each own a slice of the parameters: one
  // begin_step(), then update(params, grads, lr, first, count) for disjoint ranges that
  // together cover every parameter, in any order and on any threads. Every parameter gets
  // the bits step() gives it (the update is element by element).
  void begin_step();
  void update(std::span<float> params, std::span<const float> grads, float lr, std::size_t first,
              std::size_t count);
  const OptimizerConfig& config() const { return config_; }

 private:
  OptimizerConfig config_;
  std::vector<float> m_;
  std::vector<float> v_;
  long long steps_ = 0;
  float c1_ = 1.0f, c2_ = 1.0f;  // Adam's bias corrections of the current step
};

}  // namespace alvinn::nets
