#include "nets/conv_direct.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "nets/arch.h"
#include "nets/conv2d.h"
#include "nets/gemm.h"
#include "nets/im2col_pack.h"
#include "nets/tensor.h"
#include "tests/nets/backends.h"

namespace alvinn::nets {
namespace {

// Every case on every backend this CPU has; what each backend's kernels take is checked too
// (AVX-512: forward and weight gradient; AVX2: the forward; Eigen: none).
class ConvDirect : public ::testing::TestWithParam<Isa> {
 protected:
  const Compute cx_{GetParam()};
};

// A 64-byte aligned buffer with a band of sentinel floats after its `size` floats (the
// kernels must write nothing past them).
class Guarded {
 public:
  explicit Guarded(std::size_t size) : size(size), buffer_(size + kGuard) {
    std::fill(buffer_.data(), buffer_.data() + size + kGuard, kSentinel);
  }
  float* data() { return buffer_.data(); }
  const float* data() const { return buffer_.data(); }
  bool guards_intact() const {
    return std::all_of(buffer_.data() + size, buffer_.data() + size + kGuard,
                       [](float v) { return v == kSentinel; });
  }
  const std::size_t size;

 private:
  static constexpr std::size_t kGuard = 64;
  static constexpr float kSentinel = -7.25f;
  AlignedBuffer buffer_;
};

// The forward on the GEMM's packed path (implicit panels, bias and ReLU in the epilogue):
// channel-major, out_c × batch·P.
std::vector<float> gemm_forward(const Compute& cx, const ConvGeometry& g, int batch,
                                const std::vector<float>& x, const std::vector<float>& w,
                                const std::vector<float>& bias) {
  const int k = g.col_rows(), cols = batch * g.out_h() * g.out_w();
  const Im2colInput in{&g, batch, x.data()};
  Epilogue e;
  e.row_bias = bias.data();
  e.activation = Activation::kRelu;
  std::vector<float> cm(static_cast<std::size_t>(cols) * g.out_c);
  gemm(cx, Trans::kNo, g.out_c, cols, k, 1.0f, w.data(), k, im2col_panels(cx, in), 0.0f, cm.data(),
       cols, e);
  return cm;
}

// The direct kernels give the bits of the GEMM's packed path (same k blocks, same
// operations), on NCHW and on pixel-major input, so the built-in models train exactly as
// they did on the GEMM path. Includes geometries only the pixel-major kernels take (a 1×1
// and a 9-tap-wide kernel).
TEST_P(ConvDirect, GivesTheGemmBitsAndWritesNothingElse) {
  const ConvGeometry layers[] = {
      {3, 30, 32, 24, 5, 5, 2, 2, 0, 0}, {24, 13, 14, 36, 5, 5, 2, 2, 0, 0},
      {36, 5, 5, 48, 3, 3, 1, 1, 0, 0},  {5, 9, 31, 20, 3, 3, 2, 1, 0, 0},
      {12, 9, 14, 8, 1, 1, 1, 1, 0, 0},  {6, 12, 20, 8, 3, 9, 1, 2, 0, 0}};
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int nchw_checked = 0, pm_checked = 0, forward_checked = 0;
  for (const ConvGeometry& g : layers) {
    for (int batch : {1, 7, 64}) {
      const bool nchw = direct_forward_supported(cx_, g) && direct_weight_grad_supported(cx_, g);
      const bool pm =
          direct_forward_supported(cx_, g) && direct_weight_grad_supported(cx_, g, true);
      // The forward alone (AVX2 builds have no direct weight-gradient kernel).
      const bool forward_only = direct_forward_supported(cx_, g) && !nchw;
      if (!nchw && !pm && !forward_only) continue;
      const int k = g.col_rows(), pixels = g.out_h() * g.out_w(), cols = batch * pixels;
      std::vector<float> x(static_cast<std::size_t>(batch) * g.in_c * g.in_h * g.in_w);
      std::vector<float> w(static_cast<std::size_t>(g.out_c) * k), bias(g.out_c);
      std::vector<float> dy_pm(static_cast<std::size_t>(cols) * g.out_c);
      for (auto* v : {&x, &w, &bias, &dy_pm})
        for (auto& e : *v) e = u(rng);
      // The GEMM on implicit panels: forward channel-major (O × N·P), then NCHW and
      // pixel-major copies; dW = dY_cm · columnsᵀ.
      const Im2colInput in{&g, batch, x.data()};
      const std::size_t outs = static_cast<std::size_t>(cols) * g.out_c;
      const std::vector<float> cm = gemm_forward(cx_, g, batch, x, w, bias);
      std::vector<float> y_gemm(outs), rows_gemm(outs);
      for (int s = 0; s < batch; ++s)
        for (int o = 0; o < g.out_c; ++o)
          for (int p = 0; p < pixels; ++p) {
            const float v = cm[static_cast<std::size_t>(o) * cols + s * pixels + p];
            y_gemm[(static_cast<std::size_t>(s) * g.out_c + o) * pixels + p] = v;
            rows_gemm[(static_cast<std::size_t>(s) * pixels + p) * g.out_c + o] = v;
          }
      std::vector<float> dw_gemm(w.size()), dy_cm(dy_pm.size());
      for (int q = 0; q < cols; ++q)
        for (int o = 0; o < g.out_c; ++o)
          dy_cm[static_cast<std::size_t>(o) * cols + q] =
              dy_pm[static_cast<std::size_t>(q) * g.out_c + o];
      gemm(cx_, Trans::kNo, g.out_c, k, cols, 1.0f, dy_cm.data(), cols,
           im2col_panels_transposed(cx_, in), 0.0f, dw_gemm.data(), k, Epilogue{});
      // Built with append: GCC 12 warns falsely (-Wrestrict) on chains of operator+.
      std::string label = "c";
      label.append(std::to_string(g.in_c)).append(" k").append(std::to_string(g.kernel_w));
      label.append(" n").append(std::to_string(batch));
      if (nchw) {
        ++nchw_checked;
        Guarded rows(outs), y(outs), dw(w.size());
        Guarded scratch(std::max(conv_forward_direct_scratch(cx_, g),
                                 conv_weight_grad_direct_scratch(cx_, g, batch)));
        conv_forward_direct(cx_, g, batch, x.data(), false, w.data(), bias.data(), true,
                            rows.data(), y.data(), scratch.data());
        EXPECT_EQ(0, std::memcmp(y.data(), y_gemm.data(), outs * sizeof(float))) << label;
        EXPECT_EQ(0, std::memcmp(rows.data(), rows_gemm.data(), outs * sizeof(float))) << label;
        conv_weight_grad_direct(cx_, g, batch, x.data(), false, dy_pm.data(), dw.data(),
                                scratch.data());
        EXPECT_EQ(0, std::memcmp(dw.data(), dw_gemm.data(), dw.size * sizeof(float))) << label;
        for (const Guarded* b : {&rows, &y, &scratch, &dw}) EXPECT_TRUE(b->guards_intact());
      }
      if (forward_only) {
        ++forward_checked;
        Guarded rows(outs), y(outs), scratch(conv_forward_direct_scratch(cx_, g));
        conv_forward_direct(cx_, g, batch, x.data(), false, w.data(), bias.data(), true,
                            rows.data(), y.data(), scratch.data());
        EXPECT_EQ(0, std::memcmp(y.data(), y_gemm.data(), outs * sizeof(float))) << label;
        EXPECT_EQ(0, std::memcmp(rows.data(), rows_gemm.data(), outs * sizeof(float))) << label;
        for (const Guarded* b : {&rows, &y, &scratch}) EXPECT_TRUE(b->guards_intact());
      }
      if (pm) {
        // The same with the input pixel-major (N, H, W, C).
        ++pm_checked;
        const int plane = g.in_h * g.in_w;
        std::vector<float> x_pm(x.size());
        for (int s = 0; s < batch; ++s)
          for (int c = 0; c < g.in_c; ++c)
            for (int p = 0; p < plane; ++p)
              x_pm[(static_cast<std::size_t>(s) * plane + p) * g.in_c + c] =
                  x[(static_cast<std::size_t>(s) * g.in_c + c) * plane + p];
        Guarded rows(outs), dw(w.size());
        Guarded scratch(std::max(conv_forward_direct_scratch(cx_, g),
                                 conv_weight_grad_direct_scratch(cx_, g, batch, true)));
        conv_forward_direct(cx_, g, batch, x_pm.data(), true, w.data(), bias.data(), true,
                            rows.data(), nullptr, scratch.data());
        EXPECT_EQ(0, std::memcmp(rows.data(), rows_gemm.data(), outs * sizeof(float)))
            << "pixel-major " << label;
        conv_weight_grad_direct(cx_, g, batch, x_pm.data(), true, dy_pm.data(), dw.data(),
                                scratch.data());
        EXPECT_EQ(0, std::memcmp(dw.data(), dw_gemm.data(), dw.size * sizeof(float)))
            << "pixel-major " << label;
        for (const Guarded* b : {&rows, &scratch, &dw}) EXPECT_TRUE(b->guards_intact());
      }
    }
  }
  switch (GetParam()) {
    case Isa::kAvx512:
      EXPECT_EQ(nchw_checked, 12);
      EXPECT_EQ(pm_checked, 18);
      EXPECT_EQ(forward_checked, 6);  // the 1×1 and 9-tap kernels on NCHW input
      break;
    case Isa::kAvx2:
      EXPECT_EQ(forward_checked, 18);  // every geometry at every batch size
      EXPECT_EQ(nchw_checked + pm_checked, 0);
      break;
    case Isa::kEigen:
      EXPECT_EQ(nchw_checked + pm_checked + forward_checked, 0);
      break;
  }
}

// The built-in CNN's convolutions (built from its description, so a change of architecture
// is seen here) take both direct kernels on AVX-512, where they are the point, and the
// forward on AVX2; padded geometry, stride 3 and 7-tap kernels with 49–64 channels do not.
TEST_P(ConvDirect, WhichGeometriesTakeTheKernels) {
  const bool avx512 = GetParam() == Isa::kAvx512, avx2 = GetParam() == Isa::kAvx2;
  Network net = build_network("cnn", "test");
  int convs = 0;
  for (std::size_t i = 0; i < net.layer_count(); ++i) {
    const auto* conv = dynamic_cast<const Conv2d*>(&net.layer(i));
    if (conv == nullptr) continue;
    ++convs;
    EXPECT_EQ(direct_forward_supported(cx_, conv->geometry()), avx512 || avx2) << i;
    EXPECT_EQ(direct_weight_grad_supported(cx_, conv->geometry()), avx512) << i;
  }
  EXPECT_EQ(convs, 3);
  ConvGeometry padded{36, 5, 5, 48, 3, 3, 1, 1, 1, 1};
  EXPECT_FALSE(direct_forward_supported(cx_, padded));
  EXPECT_FALSE(direct_weight_grad_supported(cx_, padded));
  ConvGeometry stride3{3, 14, 14, 16, 3, 3, 3, 3, 0, 0};
  EXPECT_FALSE(direct_forward_supported(cx_, stride3));
  ConvGeometry wide{4, 14, 14, 64, 7, 7, 1, 1, 0, 0};
  EXPECT_FALSE(direct_weight_grad_supported(cx_, wide));
  wide.out_c = 48;
  EXPECT_EQ(direct_weight_grad_supported(cx_, wide), avx512);
}

// The forward alone over channel counts up to 64 (on AVX2 up to 8 vectors, the last one
// partly used) and short output rows at stride 1 and 2: bit for bit the GEMM on implicit
// panels, with nothing written past the outputs.
TEST_P(ConvDirect, ForwardOfManyChannelsAndShortRowsGivesTheGemmBits) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int checked = 0;
  for (int out_c : {1, 7, 9, 17, 33, 41, 49, 56, 57, 64})
    for (int in_w : {5, 9, 16})
      for (int stride : {1, 2}) {
        const ConvGeometry g{3, 6, in_w, out_c, 3, 3, stride, stride, 0, 0};
        if (!direct_forward_supported(cx_, g)) continue;
        const int batch = 2, k = g.col_rows(), pixels = g.out_h() * g.out_w();
        const int cols = batch * pixels;
        std::vector<float> x(static_cast<std::size_t>(batch) * g.in_c * g.in_h * g.in_w);
        std::vector<float> w(static_cast<std::size_t>(g.out_c) * k), bias(g.out_c);
        for (auto* v : {&x, &w, &bias})
          for (auto& e : *v) e = u(rng);
        const std::size_t outs = static_cast<std::size_t>(cols) * g.out_c;
        const std::vector<float> cm = gemm_forward(cx_, g, batch, x, w, bias);
        std::vector<float> y_gemm(outs);
        for (int s = 0; s < batch; ++s)
          for (int o = 0; o < g.out_c; ++o)
            for (int p = 0; p < pixels; ++p)
              y_gemm[(static_cast<std::size_t>(s) * g.out_c + o) * pixels + p] =
                  cm[static_cast<std::size_t>(o) * cols + s * pixels + p];
        Guarded rows(outs), y(outs), scratch(conv_forward_direct_scratch(cx_, g));
        conv_forward_direct(cx_, g, batch, x.data(), false, w.data(), bias.data(), true,
                            rows.data(), y.data(), scratch.data());
        EXPECT_EQ(0, std::memcmp(y.data(), y_gemm.data(), outs * sizeof(float)))
            << "out_c " << out_c << " in_w " << in_w << " stride " << stride;
        for (const Guarded* b : {&rows, &y, &scratch}) EXPECT_TRUE(b->guards_intact());
        ++checked;
      }
  // On AVX2 57–64 channels (8 vectors) leave no register for a tile; Eigen has no kernel.
  EXPECT_EQ(checked, GetParam() == Isa::kAvx512 ? 60 : GetParam() == Isa::kAvx2 ? 48 : 0);
}

INSTANTIATE_TEST_SUITE_P(Backends, ConvDirect, ::testing::ValuesIn(testing::test_isas()),
                         testing::isa_param_name);

}  // namespace
}  // namespace alvinn::nets
