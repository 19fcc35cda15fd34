#include "nets/network.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>

#include "nets/arch.h"
#include "nets/gemm.h"
#include "nets/losses.h"
#include "tests/nets/tolerances.h"

// Counts every operator new of the process, so a test can assert that a stretch of code
// allocates nothing. (Eigen's own blocking buffers use malloc, not new; the GEMM core
// promises no allocation after its first call of a size, so a warm-up pass runs first.)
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

TEST(Workspace, ForwardAndBackwardAllocateNothingAfterPrepare) {
  for (const char* arch : {"mlp", "cnn"}) {
    Network net = build_network(arch, "test");
    net.init(1);
    Workspace ws;
    ws.prepare(net, 16);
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

// Between consecutive convolutions the activations are pixel-major (AVX-512 builds); the
// outputs and every gradient are the same bits as with NCHW everywhere, on one and two
// threads.
TEST(Network, PixelMajorEdgesGiveTheNchwBits) {
  Network a = build_network("cnn", "test");
  Network b = build_network("cnn", "test");
  b.use_nchw_only();
  a.init(3);
  b.init(3);
#if defined(__AVX512F__)
  EXPECT_TRUE(a.pixel_major(1) && a.pixel_major(2));
#endif
  EXPECT_FALSE(a.pixel_major(0) || a.pixel_major(3));
  for (std::size_t i = 0; i <= b.layer_count(); ++i) EXPECT_FALSE(b.pixel_major(i));
  for (int threads : {1, 2}) {
    set_num_threads(threads);
    std::vector<float> out[2], grads[2];
    for (int k = 0; k < 2; ++k) {
      Network& net = k == 0 ? a : b;
      Workspace ws;
      ws.prepare(net, 9);
      fill_input(ws, 9, 4);
      std::vector<float> targets(9 * 30, 1.0f / 30);
      net.forward(ws);
      softmax_cross_entropy(ws.output(), targets.data(), &ws.output_grad());
      net.backward(ws);
      out[k].assign(ws.output().span().begin(), ws.output().span().end());
      grads[k].assign(net.grads().begin(), net.grads().end());
    }
    EXPECT_EQ(out[0], out[1]) << threads;
    EXPECT_EQ(0, std::memcmp(grads[0].data(), grads[1].data(), grads[0].size() * sizeof(float)))
        << threads;
  }
  set_num_threads(1);
}

TEST(Network, WholeNetworkGradientMatchesFiniteDifferences) {
  // A small conv → tanh → fc network with cross-entropy: checks the chaining of backward.
  Network net = build_network("in 2x5x6 | conv 3x3 3 s1 p1 tanh | flatten | fc 4", "test");
  net.init(3);
  Workspace ws;
  ws.prepare(net, 2);
  fill_input(ws, 2, 9);
  const std::vector<float> t = {0.1f, 0.2f, 0.3f, 0.4f, 0.7f, 0.1f, 0.1f, 0.1f};
  net.forward(ws);
  softmax_cross_entropy(ws.output(), t.data(), &ws.output_grad());
  net.backward(ws);
  const std::vector<float> grads(net.grads().begin(), net.grads().end());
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

TEST(Network, BatchResultsEqualSingleSampleResults) {
  // One GEMM for the batch must give each sample what it gets alone (to rounding).
  Network net = build_network("cnn", "test");
  net.init(2);
  Workspace big, one;
  big.prepare(net, 5);
  one.prepare(net, 1);
  fill_input(big, 5, 4);
  net.forward(big);
  for (int s = 0; s < 5; ++s) {
    one.input().set_batch(1);
    std::copy(big.input().sample(s), big.input().sample(s) + big.input().sample_size(),
              one.input().data());
    net.forward(one);
    for (int k = 0; k < 30; ++k) {
      EXPECT_NEAR(one.output().data()[k], big.output().sample(s)[k], 1e-4) << s << " " << k;
    }
  }
}

}  // namespace
}  // namespace alvinn::nets
