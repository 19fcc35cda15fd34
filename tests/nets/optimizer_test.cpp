#include "nets/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace alvinn::nets {
namespace {

// Minimises f(p) = Σ (p_i − i)² with the optimiser and returns the final distance.
double minimise(const OptimizerConfig& c, int steps) {
  std::vector<float> p(4, 0.0f), g(4);
  Optimizer opt(c, p.size());
  for (int s = 0; s < steps; ++s) {
    for (int i = 0; i < 4; ++i) g[i] = 2.0f * (p[i] - i);
    opt.step(p, g, c.learning_rate);
  }
  double d = 0;
  for (int i = 0; i < 4; ++i) d += (p[i] - i) * (p[i] - i);
  return std::sqrt(d);
}

TEST(Optimizer, SgdWithMomentumConverges) {
  OptimizerConfig c;
  c.kind = OptimizerKind::kSgd;
  c.learning_rate = 0.05f;
  EXPECT_LT(minimise(c, 300), 1e-3);
}

TEST(Optimizer, AdamConverges) {
  OptimizerConfig c;
  c.kind = OptimizerKind::kAdam;
  c.learning_rate = 0.05f;
  EXPECT_LT(minimise(c, 2000), 1e-2);
}

TEST(Optimizer, HandComputedSgdStep) {
  OptimizerConfig c;
  c.kind = OptimizerKind::kSgd;
  c.momentum = 0.5f;
  c.weight_decay = 0.1f;
  std::vector<float> p = {1.0f}, g = {2.0f};
  Optimizer opt(c, 1);
  opt.step(p, g, 0.1f);  // v = 2 + 0.1 → p = 1 − 0.21
  EXPECT_FLOAT_EQ(p[0], 0.79f);
  opt.step(p, g, 0.1f);  // v = 0.5·2.1 + 2 + 0.079 = 3.129 → p = 0.79 − 0.3129
  EXPECT_NEAR(p[0], 0.4771f, 1e-6);
}

TEST(Optimizer, FirstAdamStepIsTheLearningRate) {
  // Bias-corrected Adam moves each parameter by ≈ lr·sign(g) on its first step.
  OptimizerConfig c;
  std::vector<float> p = {0.0f, 0.0f}, g = {3.0f, -0.01f};
  Optimizer opt(c, 2);
  opt.step(p, g, 0.01f);
  EXPECT_NEAR(p[0], -0.01f, 1e-6);
  EXPECT_NEAR(p[1], 0.01f, 1e-5);
}

TEST(Optimizer, WeightDecayShrinksWithoutGradient) {
  for (auto kind : {OptimizerKind::kSgd, OptimizerKind::kAdam}) {
    OptimizerConfig c;
    c.kind = kind;
    c.weight_decay = 0.5f;
    std::vector<float> p = {1.0f}, g = {0.0f};
    Optimizer opt(c, 1);
    opt.step(p, g, 0.1f);
    EXPECT_LT(p[0], 1.0f);
    EXPECT_GT(p[0], 0.9f);
  }
}

TEST(LrSchedule, ConstantStepAndCosine) {
  OptimizerConfig c;
  c.learning_rate = 1.0f;
  EXPECT_FLOAT_EQ(scheduled_learning_rate(c, 7), 1.0f);
  c.schedule = LrSchedule::kStep;
  c.step_epochs = 3;
  c.step_gamma = 0.5f;
  EXPECT_FLOAT_EQ(scheduled_learning_rate(c, 2), 1.0f);
  EXPECT_FLOAT_EQ(scheduled_learning_rate(c, 3), 0.5f);
  EXPECT_FLOAT_EQ(scheduled_learning_rate(c, 6), 0.25f);
  c.schedule = LrSchedule::kCosine;
  c.total_epochs = 10;
  EXPECT_FLOAT_EQ(scheduled_learning_rate(c, 0), 1.0f);
  EXPECT_NEAR(scheduled_learning_rate(c, 5), 0.5f, 1e-6);
  EXPECT_NEAR(scheduled_learning_rate(c, 10), 0.0f, 1e-6);
}

TEST(Optimizer, ValidationReportsEveryProblem) {
  OptimizerConfig c;
  c.learning_rate = -1.0f;
  c.momentum = 1.5f;
  c.weight_decay = -0.1f;
  EXPECT_EQ(validate_optimizer_config(c).size(), 3u);
  EXPECT_TRUE(validate_optimizer_config(OptimizerConfig{}).empty());
}

}  // namespace
}  // namespace alvinn::nets
