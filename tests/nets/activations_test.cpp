#include "nets/activations.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/nets/gradcheck.h"

namespace alvinn::nets {
namespace {

Tensor inputs_away_from_zero() {
  // Values in ±[0.1, 1.5]: no finite-difference step crosses ReLU's kink.
  Tensor x(2, {2, 3, 4});
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.1f, 1.5f);
  std::bernoulli_distribution sign(0.5);
  for (auto& v : x.span()) v = sign(rng) ? u(rng) : -u(rng);
  return x;
}

TEST(ActivationLayer, HandComputedForward) {
  Tensor x(1, {3, 1, 1});
  x.data()[0] = -2.0f;
  x.data()[1] = 0.0f;
  x.data()[2] = 1.0f;
  Tensor y(1, {3, 1, 1});
  ActivationLayer relu({3, 1, 1}, ActivationKind::kRelu);
  StandaloneLayer(relu, x.n()).forward(x, y);
  EXPECT_EQ(y.data()[0], 0.0f);
  EXPECT_EQ(y.data()[1], 0.0f);
  EXPECT_EQ(y.data()[2], 1.0f);
  ActivationLayer tanh_layer({3, 1, 1}, ActivationKind::kTanh);
  StandaloneLayer(tanh_layer, x.n()).forward(x, y);
  EXPECT_NEAR(y.data()[0], -0.9640276f, 1e-6);
  EXPECT_NEAR(y.data()[2], 0.7615942f, 1e-6);
  ActivationLayer sigmoid({3, 1, 1}, ActivationKind::kSigmoid);
  StandaloneLayer(sigmoid, x.n()).forward(x, y);
  EXPECT_NEAR(y.data()[0], 0.1192029f, 1e-6);
  EXPECT_NEAR(y.data()[1], 0.5f, 1e-7);
  EXPECT_NEAR(y.data()[2], 0.7310586f, 1e-6);
}

TEST(ActivationLayer, GradientsMatchFiniteDifferences) {
  for (ActivationKind kind :
       {ActivationKind::kRelu, ActivationKind::kTanh, ActivationKind::kSigmoid}) {
    ActivationLayer a({2, 3, 4}, kind);
    testing::check_layer_gradients(a, inputs_away_from_zero(), activation_name(kind));
  }
}

TEST(Flatten, KeepsNchwOrderAndGradients) {
  Flatten f({2, 3, 4});
  EXPECT_EQ(f.output_shape(), (SampleShape{24, 1, 1}));
  Tensor x = inputs_away_from_zero();
  Tensor y(2, f.output_shape());
  StandaloneLayer(f, x.n()).forward(x, y);
  EXPECT_EQ(y.at(1, 13, 0, 0), x.at(1, 1, 0, 1));
  testing::check_layer_gradients(f, x, "flatten");
}

}  // namespace
}  // namespace alvinn::nets
