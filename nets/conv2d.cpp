#include "nets/conv2d.h"

#include <cmath>
#include <cstring>

#include "common/error.h"
#include "nets/gemm.h"
#include "nets/im2col_pack.h"

namespace alvinn::nets {

Conv2d::Conv2d(const ConvGeometry& g, bool relu) : g_(g), relu_(relu) { ALVINN_CHECK(g_.valid()); }

std::string Conv2d::describe() const {
  // Built with append: GCC 12 warns falsely (-Wrestrict) on chains of operator+.
  std::string s = "conv ";
  s.append(std::to_string(g_.kernel_h)).append("x").append(std::to_string(g_.kernel_w));
  s.append(" ").append(std::to_string(g_.out_c));
  if (g_.stride_h != 1 || g_.stride_w != 1) {
    s.append(" s").append(std::to_string(g_.stride_h));
    if (g_.stride_w != g_.stride_h) s.append("x").append(std::to_string(g_.stride_w));
  }
  if (g_.pad_h != 0 || g_.pad_w != 0) {
    s.append(" p").append(std::to_string(g_.pad_h));
    if (g_.pad_w != g_.pad_h) s.append("x").append(std::to_string(g_.pad_w));
  }
  if (relu_) s.append(" relu");
  return s;
}

std::size_t Conv2d::param_count() const {
  return static_cast<std::size_t>(g_.out_c) * g_.col_rows() + g_.out_c;
}

std::size_t Conv2d::scratch_floats(int batch) const {
  const std::size_t cols = static_cast<std::size_t>(batch) * g_.out_h() * g_.out_w();
  return static_cast<std::size_t>(g_.col_rows()) * cols + static_cast<std::size_t>(g_.out_c) * cols;
}

void Conv2d::init(std::mt19937_64& rng, InitKind kind) {
  const int fan_in = g_.col_rows();
  const int fan_out = g_.out_c * g_.kernel_h * g_.kernel_w;
  const float limit =
      kind == InitKind::kHe ? std::sqrt(6.0f / fan_in) : std::sqrt(6.0f / (fan_in + fan_out));
  const std::size_t weights = static_cast<std::size_t>(g_.out_c) * fan_in;
  for (std::size_t i = 0; i < weights; ++i) params_[i] = uniform_symmetric(rng, limit);
  for (int o = 0; o < g_.out_c; ++o) params_[weights + o] = 0.0f;
}

namespace {

// True when the forward gathers its GEMM's B panels straight from the image (implicit
// im2col) instead of writing the columns out first: for one sample (inference latency),
// when the GEMM core would take its packed path anyway (more than 6 rows of C and 16
// columns; thin products keep the direct kernels, which read a materialised B). Larger
// batches materialise the columns because the backward (training) needs them for dW: measured
// at batch 64, gathering the panels and then running im2col again in the backward is slower
// than one im2col shared by both passes.
bool gathers(const ConvGeometry& g, int n) {
  return n == 1 && !g.is_pointwise() && g.out_c > 6 && g.out_h() * g.out_w() > 16;
}

}  // namespace

void Conv2d::forward(const Tensor& x, Tensor& y, float* scratch) {
  const int n = x.n();
  const int k = g_.col_rows();
  const int pixels = g_.out_h() * g_.out_w();
  const int cols = n * pixels;
  float* columns = scratch;
  float* out_cm = scratch + static_cast<std::size_t>(k) * cols;
  const float* w = params_.data();
  // Bias (one per output channel = row of C) and ReLU ride in the GEMM's final write.
  Epilogue epilogue;
  epilogue.row_bias = w + static_cast<std::size_t>(g_.out_c) * k;
  epilogue.activation = relu_ ? Activation::kRelu : Activation::kNone;
  // For one sample, channel-major (O, P) is NCHW already: the GEMM writes y directly.
  float* c = n == 1 ? y.data() : out_cm;
  if (g_.is_pointwise() && n == 1) {
    // A pointwise convolution of one sample reads the input as its own column matrix.
    gemm(Trans::kNo, Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, x.data(), cols, 0.0f, c, cols,
         epilogue);
  } else if (gathers(g_, n)) {
    const Im2colInput src{&g_, n, x.data()};
    gemm(Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, im2col_panels(src), 0.0f, c, cols, epilogue);
  } else {
    im2col(g_, n, x.data(), columns);
    gemm(Trans::kNo, Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, columns, cols, 0.0f, c, cols,
         epilogue);
  }
  if (n == 1) return;
  // Channel-major (O, N, P) → NCHW (N, O, P).
  for (int s = 0; s < n; ++s) {
    float* ys = y.sample(s);
    for (int o = 0; o < g_.out_c; ++o) {
      std::memcpy(
          ys + static_cast<std::size_t>(o) * pixels,
          out_cm + static_cast<std::size_t>(o) * cols + static_cast<std::size_t>(s) * pixels,
          sizeof(float) * pixels);
    }
  }
}

void Conv2d::backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                      float* scratch) {
  const int n = x.n();
  const int k = g_.col_rows();
  const int pixels = g_.out_h() * g_.out_w();
  const int cols = n * pixels;
  float* columns = scratch;
  float* dy_cm = scratch + static_cast<std::size_t>(k) * cols;
  float* dw = grads_.data();
  float* db = dw + static_cast<std::size_t>(g_.out_c) * k;
  // dY from NCHW to channel-major (O, N·P), through the fused ReLU (dY · [y > 0]); the
  // bias gradient is its row sums.
  for (int o = 0; o < g_.out_c; ++o) {
    float* dst = dy_cm + static_cast<std::size_t>(o) * cols;
    float sum = 0.0f;
    for (int s = 0; s < n; ++s) {
      const std::size_t at = static_cast<std::size_t>(o) * pixels;
      const float* src = dy.sample(s) + at;
      float* d = dst + static_cast<std::size_t>(s) * pixels;
      if (relu_) {
        const float* ys = y.sample(s) + at;
        for (int p = 0; p < pixels; ++p) {
          d[p] = ys[p] > 0.0f ? src[p] : 0.0f;
          sum += d[p];
        }
      } else {
        for (int p = 0; p < pixels; ++p) {
          d[p] = src[p];
          sum += src[p];
        }
      }
    }
    db[o] = sum;
  }
  const bool direct = g_.is_pointwise() && n == 1;
  // dW = dY_cm · columnsᵀ   (O × K); the columns are forward's, unless it gathered them.
  if (gathers(g_, n)) im2col(g_, n, x.data(), columns);
  const float* b_mat = direct ? x.data() : columns;
  gemm(Trans::kNo, Trans::kYes, g_.out_c, k, cols, 1.0f, dy_cm, cols, b_mat, cols, 0.0f, dw, k);
  if (dx == nullptr) return;
  // dColumns = Wᵀ · dY_cm  (K × N·P), then scattered back to the input pixels.
  if (direct) {
    gemm(Trans::kYes, Trans::kNo, k, cols, g_.out_c, 1.0f, params_.data(), k, dy_cm, cols, 0.0f,
         dx->data(), cols);
    return;
  }
  gemm(Trans::kYes, Trans::kNo, k, cols, g_.out_c, 1.0f, params_.data(), k, dy_cm, cols, 0.0f,
       columns, cols);
  col2im(g_, n, columns, dx->data());
}

}  // namespace alvinn::nets
