#include "nets/optimizer.h"

#include <cmath>
#include <numbers>

#include "common/error.h"

namespace alvinn::nets {

std::vector<std::string> validate_optimizer_config(const OptimizerConfig& c) {
  std::vector<std::string> p;
  if (!(c.learning_rate > 0.0f) || !std::isfinite(c.learning_rate))
    p.push_back("learning rate must be positive");
  if (!(c.momentum >= 0.0f && c.momentum < 1.0f)) p.push_back("momentum must be in [0, 1)");
  if (!(c.beta1 >= 0.0f && c.beta1 < 1.0f) || !(c.beta2 >= 0.0f && c.beta2 < 1.0f))
    p.push_back("Adam betas must be in [0, 1)");
  if (!(c.epsilon > 0.0f)) p.push_back("Adam epsilon must be positive");
  if (!(c.weight_decay >= 0.0f)) p.push_back("weight decay must be ≥ 0");
  if (c.schedule == LrSchedule::kStep && (c.step_epochs < 1 || !(c.step_gamma > 0.0f)))
    p.push_back("step schedule needs step_epochs ≥ 1 and gamma > 0");
  if (c.schedule == LrSchedule::kCosine && c.total_epochs < 1)
    p.push_back("cosine schedule needs total_epochs ≥ 1");
  return p;
}

float scheduled_learning_rate(const OptimizerConfig& c, int epoch) {
  switch (c.schedule) {
    case LrSchedule::kConstant:
      return c.learning_rate;
    case LrSchedule::kStep:
      return c.learning_rate *
             static_cast<float>(std::pow(c.step_gamma, epoch / std::max(1, c.step_epochs)));
    case LrSchedule::kCosine: {
      const double t = std::min(1.0, static_cast<double>(epoch) / std::max(1, c.total_epochs));
      return static_cast<float>(c.learning_rate * 0.5 * (1.0 + std::cos(std::numbers::pi * t)));
    }
  }
  return c.learning_rate;
}

Optimizer::Optimizer(const OptimizerConfig& config, std::size_t param_count)
    : config_(config), m_(param_count, 0.0f) {
  if (config_.kind == OptimizerKind::kAdam) v_.assign(param_count, 0.0f);
}

void Optimizer::step(std::span<float> params, std::span<const float> grads, float lr) {
  begin_step();
  update(params, grads, lr, 0, m_.size());
}

void Optimizer::begin_step() {
  if (config_.kind != OptimizerKind::kAdam) return;
  ++steps_;
  const float b1 = config_.beta1, b2 = config_.beta2;
  c1_ = 1.0f / (1.0f - static_cast<float>(std::pow(b1, static_cast<double>(steps_))));
  c2_ = 1.0f / (1.0f - static_cast<float>(std::pow(b2, static_cast<double>(steps_))));
}

void Optimizer::update(std::span<float> params, std::span<const float> grads, float lr,
                       std::size_t first, std::size_t count) {
  ALVINN_CHECK(params.size() == m_.size() && grads.size() == m_.size());
  ALVINN_CHECK(first <= m_.size() && count <= m_.size() - first);
  const std::size_t end = first + count;
  const float wd = config_.weight_decay;
  if (config_.kind == OptimizerKind::kSgd) {
    const float mu = config_.momentum;
    for (std::size_t i = first; i < end; ++i) {
      m_[i] = mu * m_[i] + grads[i] + wd * params[i];
      params[i] -= lr * m_[i];
    }
    return;
  }
  const float b1 = config_.beta1, b2 = config_.beta2, eps = config_.epsilon;
  const float c1 = c1_, c2 = c2_;
  for (std::size_t i = first; i < end; ++i) {
    const float g = grads[i];
    m_[i] = b1 * m_[i] + (1.0f - b1) * g;
    v_[i] = b2 * v_[i] + (1.0f - b2) * g * g;
    params[i] -= lr * ((m_[i] * c1) / (std::sqrt(v_[i] * c2) + eps) + wd * params[i]);
  }
}

}  // namespace alvinn::nets
