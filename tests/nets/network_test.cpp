#include "nets/network.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <utility>

#include "nets/arch.h"
#include "nets/losses.h"
#include "nets/thread_pool.h"
#include "tests/nets/backends.h"
#include "tests/nets/tolerances.h"

// Counts every operator new of the process, so a test can assert that a stretch of code
// allocates nothing. (The GEMM core promises no allocation after its first call of a size,
// so a warm-up pass runs first. Eigen allocates with malloc, not new: the Eigen backend keeps
// its GEMM buffers on the stack and its operands plain, nets/eigen/product.cpp.)
namespace {
std::atomic<long long> g_news{0};
}
// The replacements pair malloc with free on purpose; GCC cannot see that they match.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace alvinn::nets {
namespace {

void fill_input(Workspace& ws, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  ws.input().set_batch(n);
  for (auto& v : ws.input().span()) v = u(rng);
}

// Every case on every backend this CPU has.
class NetworkBackend : public ::testing::TestWithParam<Isa> {};

TEST_P(NetworkBackend, ForwardAndBackwardAllocateNothingAfterPrepare) {
  ThreadPool pool(2);
  for (const char* arch : {"mlp", "cnn"}) {
    Network net = build_network(arch, "test");
    net.init(1);
    Workspace ws;
    ws.prepare(net, 16, Compute(GetParam(), &pool));
    std::vector<float> targets(16 * 30, 1.0f / 30);
    const float* input_ptr = ws.input().data();
    const float* output_ptr = ws.output().data();
    auto pass = [&](int n) {
      fill_input(ws, n, 5);
      net.forward(ws);
      softmax_cross_entropy(ws.output(), targets.data(), &ws.output_grad());
      net.backward(ws);
    };
    pass(16);  // warm-up: the GEMM core sizes its packing buffers on first use
    pass(7);
    const long long before = g_news.load();
    pass(16);
    pass(7);  // a smaller last batch reuses the same buffers
    EXPECT_EQ(g_news.load(), before) << arch;
    EXPECT_EQ(ws.input().data(), input_ptr);
    EXPECT_EQ(ws.output().data(), output_ptr);
  }
}

// Runs arch with the default layouts and with NCHW everywhere (same weights, same input) on
// backend isa and expects the same outputs and gradients bit for bit, and every pixel-major
// activation to be the NCHW one transposed. Returns which activations were pixel-major.
std::vector<bool> expect_layouts_give_the_same_bits(Isa isa, const std::string& arch, int batch,
                                                    int threads) {
  Network a = build_network(arch, "test");
  Network b = build_network(arch, "test");
  a.init(3);
  b.init(3);
  ThreadPool pool(threads);
  const Compute cx(isa, &pool);
  Workspace ws[2];
  std::vector<float> grads[2];
  for (int k = 0; k < 2; ++k) {
    Network& net = k == 0 ? a : b;
    ws[k].prepare(net, batch, cx, k == 0 ? Layouts::kFastest : Layouts::kNchwOnly);
    fill_input(ws[k], batch, 4);
    net.forward(ws[k]);
    std::vector<float> targets(static_cast<std::size_t>(batch) * net.output_shape().c,
                               1.0f / static_cast<float>(net.output_shape().c));
    softmax_cross_entropy(ws[k].output(), targets.data(), &ws[k].output_grad());
    net.backward(ws[k]);
    grads[k].assign(ws[k].param_grads().begin(), ws[k].param_grads().end());
  }
  // Built with append: GCC 12 warns falsely (-Wrestrict) on chains of operator+.
  std::string label = arch;
  label.append(" n").append(std::to_string(batch)).append(" t").append(std::to_string(threads));
  label.append(" ").append(isa_name(isa));
  EXPECT_EQ(0, std::memcmp(ws[0].output().data(), ws[1].output().data(),
                           ws[0].output().size() * sizeof(float)))
      << label;
  EXPECT_EQ(0, std::memcmp(grads[0].data(), grads[1].data(), grads[0].size() * sizeof(float)))
      << label;
  std::vector<bool> pm(a.layer_count() + 1);
  for (std::size_t i = 0; i <= a.layer_count(); ++i) {
    EXPECT_EQ(ws[1].layout(i), Layout::kNchw);
    pm[i] = ws[0].layout(i) == Layout::kPixelMajor;
    const Tensor& t = ws[0].activation(i);
    const Tensor& ref = ws[1].activation(i);
    const SampleShape sh = ref.shape();
    const int plane = sh.h * sh.w;
    int mismatches = 0;
    for (int n = 0; n < batch; ++n)
      for (int c = 0; c < sh.c; ++c)
        for (int p = 0; p < plane; ++p) {
          const float want = ref.data()[(static_cast<std::size_t>(n) * sh.c + c) * plane + p];
          const std::size_t at = pm[i] ? (static_cast<std::size_t>(n) * plane + p) * sh.c + c
                                       : (static_cast<std::size_t>(n) * sh.c + c) * plane + p;
          if (t.data()[at] != want) ++mismatches;
        }
    EXPECT_EQ(mismatches, 0) << label << " activation " << i;
  }
  EXPECT_FALSE(pm.front() || pm.back()) << label;  // input and output stay NCHW
  return pm;
}

// Between consecutive convolutions the activations are pixel-major (on AVX-512, whose direct
// kernels read and write it): the same outputs and gradients as with NCHW everywhere, on one
// and two threads, batch 1 (the driving policy) and 64 (training).
TEST_P(NetworkBackend, PixelMajorEdgesGiveTheNchwBits) {
  const Isa isa = GetParam();
  for (auto [batch, threads] : {std::pair{9, 1}, std::pair{1, 1}, std::pair{64, 2}}) {
    const std::vector<bool> pm = expect_layouts_give_the_same_bits(isa, "cnn", batch, threads);
    EXPECT_EQ(pm[1] && pm[2], isa == Isa::kAvx512);
    EXPECT_FALSE(pm[3]);  // conv3 → flatten
  }
  // Without fused ReLUs (the gradient arrives pixel-major and is copied, not masked).
  expect_layouts_give_the_same_bits(
      isa, "in 3x30x32 | conv 5x5 12 s2 | conv 3x3 16 | flatten | fc 30", 5, 1);
  // Edges that stay NCHW: a 1×1 kernel after (its NCHW weight gradient takes another GEMM
  // family), 11 input channels (no run of 2–7 divides them), a padded convolution.
  for (const char* arch :
       {"in 3x30x32 | conv 5x5 12 s2 relu | conv 1x1 8 relu | flatten | fc 30",
        "in 3x30x32 | conv 3x3 11 s2 relu | conv 3x3 8 relu | flatten | fc 30",
        "in 3x30x32 | conv 3x3 12 s2 relu | conv 3x3 8 p1 relu | flatten | fc 30"}) {
    const std::vector<bool> pm = expect_layouts_give_the_same_bits(isa, arch, 5, 1);
    EXPECT_FALSE(pm[2]) << arch;
  }
}

TEST_P(NetworkBackend, WholeNetworkGradientMatchesFiniteDifferences) {
  // A small conv → tanh → fc network with cross-entropy: checks the chaining of backward.
  Network net = build_network("in 2x5x6 | conv 3x3 3 s1 p1 tanh | flatten | fc 4", "test");
  net.init(3);
  Workspace ws;
  ws.prepare(net, 2, Compute(GetParam()));
  fill_input(ws, 2, 9);
  const std::vector<float> t = {0.1f, 0.2f, 0.3f, 0.4f, 0.7f, 0.1f, 0.1f, 0.1f};
  net.forward(ws);
  softmax_cross_entropy(ws.output(), t.data(), &ws.output_grad());
  net.backward(ws);
  const std::vector<float> grads(ws.param_grads().begin(), ws.param_grads().end());
  auto params = net.params();
  const float h = testing::kFdStep;
  for (std::size_t i = 0; i < params.size(); i += 3) {
    const float keep = params[i];
    params[i] = keep + h;
    net.forward(ws);
    const double plus = softmax_cross_entropy(ws.output(), t.data(), nullptr);
    params[i] = keep - h;
    net.forward(ws);
    const double minus = softmax_cross_entropy(ws.output(), t.data(), nullptr);
    params[i] = keep;
    const double numeric = (plus - minus) / (2 * h);
    EXPECT_LE(std::abs(grads[i] - numeric) / std::max(1e-2, std::abs(grads[i]) + std::abs(numeric)),
              testing::kFdRelTol)
        << "param " << i;
  }
}

TEST(Network, InitIsSeeded) {
  Network a = build_network("cnn", "test"), b = build_network("cnn", "test"),
          c = build_network("cnn", "test");
  a.init(5);
  b.init(5);
  c.init(6);
  EXPECT_TRUE(std::equal(a.params().begin(), a.params().end(), b.params().begin()));
  EXPECT_FALSE(std::equal(a.params().begin(), a.params().end(), c.params().begin()));
}

TEST_P(NetworkBackend, BatchResultsEqualSingleSampleResults) {
  // One GEMM for the batch must give each sample what it gets alone (to rounding).
  Network net = build_network("cnn", "test");
  net.init(2);
  Workspace big, one;
  big.prepare(net, 5, Compute(GetParam()));
  one.prepare(net, 1, Compute(GetParam()));
  fill_input(big, 5, 4);
  net.forward(big);
  for (int s = 0; s < 5; ++s) {
    one.input().set_batch(1);
    std::copy(big.input().sample(s), big.input().sample(s) + big.input().sample_size(),
              one.input().data());
    net.forward(one);
    for (int k = 0; k < 30; ++k) {
      EXPECT_NEAR(one.output().data()[k], big.output().sample(s)[k], testing::kBatchVsSingleTol)
          << s << " " << k;
    }
  }
}

// A workspace belongs to the network it was prepared for, not to another one of the same
// shape.
TEST(Workspace, RefusesAnotherNetwork) {
  Network a = build_network("mlp", "test"), b = build_network("mlp", "test");
  Workspace ws;
  ws.prepare(a, 1);
  EXPECT_TRUE(ws.prepared_for(a));
  EXPECT_FALSE(ws.prepared_for(b));
  EXPECT_DEATH(b.forward(ws), "prepared_for");
}

INSTANTIATE_TEST_SUITE_P(Backends, NetworkBackend, ::testing::ValuesIn(testing::test_isas()),
                         testing::isa_param_name);

}  // namespace
}  // namespace alvinn::nets
