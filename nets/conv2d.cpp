#include "nets/conv2d.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/error.h"
#include "nets/conv_direct.h"
#include "nets/gemm.h"
#include "nets/im2col_pack.h"
#include "nets/transpose.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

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

Conv2d::Scratch Conv2d::scratch_layout(int batch) const {
  // Each area starts on a 64-byte boundary (the direct kernels' buffers need it).
  const auto round = [](std::size_t floats) { return (floats + 15) / 16 * 16; };
  const std::size_t cols = static_cast<std::size_t>(batch) * g_.out_h() * g_.out_w();
  const std::size_t out = static_cast<std::size_t>(g_.out_c) * cols;
  Scratch s;
  s.out = round(static_cast<std::size_t>(g_.col_rows()) * cols);
  s.dy_rows = s.out + round(out);
  s.w_perm = s.dy_rows + (direct_weight_grad_supported(g_, in_pm_) ? round(out) : 0);
  s.direct = s.w_perm + (in_pm_ ? round(static_cast<std::size_t>(g_.out_c) * g_.col_rows()) : 0);
  std::size_t direct = 0;
  if (forward_is_direct()) direct = conv_forward_direct_scratch(g_);
  direct = std::max(direct, conv_weight_grad_direct_scratch(g_, batch, in_pm_));
  s.total = s.direct + round(direct);
  return s;
}

bool Conv2d::nchw_weight_grad_packed() const {
  return direct_weight_grad_supported(g_) || implicit_im2col_is_fast(g_);
}

bool Conv2d::can_take_pixel_major_input() const {
  // Also on NCHW the forward must be direct and dW on the direct kernel or implicit panels
  // (the GEMM's packed path): then both layouts sum every element in the same order.
  return direct_forward_supported(g_) && direct_weight_grad_supported(g_, true) &&
         nchw_weight_grad_packed();
}

bool Conv2d::can_give_pixel_major_output() const {
  // The output is the direct forward's rows; its gradient comes back pixel-major, which
  // only the direct weight-gradient path reads.
  return forward_is_direct() && direct_weight_grad_supported(g_, in_pm_);
}

void Conv2d::set_pixel_major(bool input, bool output) {
  ALVINN_CHECK(!input || can_take_pixel_major_input());
  const bool saved = in_pm_;
  in_pm_ = input;
  const bool output_ok = !output || can_give_pixel_major_output();
  if (!output_ok) in_pm_ = saved;
  ALVINN_CHECK(output_ok);
  out_pm_ = output;
}

std::size_t Conv2d::scratch_floats(int batch) const { return scratch_layout(batch).total; }

bool Conv2d::forward_is_direct() const {
  if (in_pm_) return true;  // set_pixel_major checked it
#if defined(__AVX512F__)
  // The backward's dW reads forward's columns when neither the direct kernel nor implicit
  // panels apply to it; then forward materialises them (and its GEMM may take a direct
  // small-product kernel, which sums in another order than the direct forward).
  return direct_forward_supported(g_) && nchw_weight_grad_packed();
#else
  // AVX2 has no direct dW kernel and no implicit panels: the forward is direct and the
  // backward builds the column matrix for dW itself (both paths sum as the packed GEMM).
  return direct_forward_supported(g_);
#endif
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

// dst[0:count] = src[0:count]. The channel-major ↔ NCHW copies move rows of one output plane
// (9–182 floats): inline vector copies instead of a library call per row.
inline void copy_row(float* dst, const float* src, int count) {
#if defined(__AVX512F__)
  int p = 0;
  for (; p + 16 <= count; p += 16) _mm512_storeu_ps(dst + p, _mm512_loadu_ps(src + p));
  if (p < count) {
    const auto tail = static_cast<__mmask16>((1u << (count - p)) - 1u);
    _mm512_mask_storeu_ps(dst + p, tail, _mm512_maskz_loadu_ps(tail, src + p));
  }
#else
  std::memcpy(dst, src, sizeof(float) * count);
#endif
}

// Row o of the channel-major gradient: dY of every sample's plane o, through the fused ReLU
// (dY · [y > 0]) when y is given; returns the row's sum (the bias gradient). The sum runs in
// 16 lanes (one fixed order for a given shape) and not as one serial chain of adds, which
// was most of conv1's backward.
float gather_grad_row(const Tensor& dy, const Tensor* y, std::size_t at, int pixels, float* dst) {
  const int n = dy.n();
#if defined(__AVX512F__)
  __m512 sum = _mm512_setzero_ps();
  const __m512 zero = _mm512_setzero_ps();
  for (int s = 0; s < n; ++s) {
    const float* src = dy.sample(s) + at;
    const float* ys = y != nullptr ? y->sample(s) + at : nullptr;
    float* d = dst + static_cast<std::size_t>(s) * pixels;
    for (int p = 0; p < pixels; p += 16) {
      const auto m = static_cast<__mmask16>(pixels - p >= 16 ? 0xffff : (1u << (pixels - p)) - 1u);
      __m512 v = _mm512_maskz_loadu_ps(m, src + p);
      if (ys != nullptr) {
        v = _mm512_maskz_mov_ps(
            _mm512_cmp_ps_mask(_mm512_maskz_loadu_ps(m, ys + p), zero, _CMP_GT_OQ), v);
      }
      _mm512_mask_storeu_ps(d + p, m, v);
      sum = _mm512_add_ps(sum, v);
    }
  }
  return _mm512_reduce_add_ps(sum);
#else
  float sum = 0.0f;
  for (int s = 0; s < n; ++s) {
    const float* src = dy.sample(s) + at;
    const float* ys = y != nullptr ? y->sample(s) + at : nullptr;
    float* d = dst + static_cast<std::size_t>(s) * pixels;
    for (int p = 0; p < pixels; ++p) {
      d[p] = ys == nullptr || ys[p] > 0.0f ? src[p] : 0.0f;
      sum += d[p];
    }
  }
  return sum;
#endif
}

// The samples of a pixel-major column gradient whose rows the GEMM has finished, and how
// far col2im has got through them.
struct Col2imProgress {
  const ConvGeometry* g;
  int batch;
  const float* rows;  // (batch·P) × K
  float* dx;          // batch NCHW, or pixel-major
  int done;           // samples summed into dx so far
  bool pixel_major;   // rows' columns in (i, j, c) order and dx pixel-major
};

// Epilogue::rows_done: col2im of every sample whose P rows are all below row_end.
void col2im_finished_samples(void* ctx, int /*row_begin*/, int row_end) {
  auto& s = *static_cast<Col2imProgress*>(ctx);
  const ConvGeometry& g = *s.g;
  const int pixels = g.out_h() * g.out_w();
  const int finished = std::min(s.batch, row_end / pixels);
  if (finished <= s.done) return;
  const float* rows = s.rows + static_cast<std::size_t>(s.done) * pixels * g.col_rows();
  float* dx = s.dx + static_cast<std::size_t>(s.done) * g.in_c * g.in_h * g.in_w;
  if (s.pixel_major) {
    col2im_pixel_major_to_pixel_major(g, finished - s.done, rows, dx);
  } else {
    col2im_pixel_major(g, finished - s.done, rows, dx);
  }
  s.done = finished;
}

}  // namespace

void Conv2d::forward(const Tensor& x, Tensor& y, float* scratch) {
  const int n = x.n();
  const int k = g_.col_rows();
  const int pixels = g_.out_h() * g_.out_w();
  const int cols = n * pixels;
  const Scratch at = scratch_layout(n);
  float* columns = scratch;
  float* out_cm = scratch + at.out;
  const float* w = params_.data();
  const float* bias = w + static_cast<std::size_t>(g_.out_c) * k;
  if (forward_is_direct()) {
    // The direct kernel: the image read in place, no column panels. Its pixel-major rows
    // are the output itself when the next layer takes them, else they stay in the out
    // area (the backward's ReLU mask) and y gets the NCHW copy.
    conv_forward_direct(g_, n, x.data(), in_pm_, w, bias, relu_, out_pm_ ? y.data() : out_cm,
                        out_pm_ ? nullptr : y.data(), scratch + at.direct);
    return;
  }
  // Bias (one per output channel = row of C) and ReLU ride in the GEMM's final write.
  Epilogue epilogue;
  epilogue.row_bias = bias;
  epilogue.activation = relu_ ? Activation::kRelu : Activation::kNone;
  // For one sample, channel-major (O, P) is NCHW already: the GEMM writes y directly.
  float* c = n == 1 ? y.data() : out_cm;
  if (g_.is_pointwise() && n == 1) {
    // A pointwise convolution of one sample reads the input as its own column matrix.
    gemm(Trans::kNo, Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, x.data(), cols, 0.0f, c, cols,
         epilogue);
  } else if (implicit_im2col_is_fast(g_)) {
    // The GEMM's B panels built straight from the image: the column matrix is never stored.
    const Im2colInput in{&g_, n, x.data()};
    gemm(Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, im2col_panels(in), 0.0f, c, cols, epilogue);
  } else {
    // Geometry the implicit panels have no vector path for (input rows > 32 floats, kernels
    // one tap wide): materialised columns, shared with the backward's dW (unless the direct
    // kernel takes that).
    im2col(g_, n, x.data(), columns);
    gemm(Trans::kNo, Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, columns, cols, 0.0f, c, cols,
         epilogue);
  }
  if (n == 1) return;
  // Channel-major (O, N, P) → NCHW (N, O, P).
  for (int s = 0; s < n; ++s) {
    float* ys = y.sample(s);
    for (int o = 0; o < g_.out_c; ++o) {
      copy_row(ys + static_cast<std::size_t>(o) * pixels,
               out_cm + static_cast<std::size_t>(o) * cols + static_cast<std::size_t>(s) * pixels,
               pixels);
    }
  }
}

namespace {

// The pixel-major gradient through the fused ReLU: dst = src · [keep > 0], keep being the
// layer's output rows in the same layout (dst may be src).
void mask_rows(float* dst, const float* src, const float* keep, std::size_t floats) {
  for (std::size_t i = 0; i < floats; ++i) dst[i] = keep[i] > 0.0f ? src[i] : 0.0f;
}

// The bias gradient (column sums of the pixel-major gradient, width ≤ 64 channels) summed
// as gather_grad_row sums a channel: 16 lane sums, lane l taking each sample's pixels
// l, l + 16, … in order (and + 0 for the lanes past a sample's last pixel), then one
// reduction of the 16 lanes. So the bias gradient has the bits of the channel-major path.
void bias_grad(const float* rows, int batch, int pixels, int width, float* db) {
  ALVINN_CHECK(width <= 64);
  float lane[16][64] = {};
  for (int s = 0; s < batch; ++s) {
    for (int p = 0; p < pixels; ++p, rows += width) {
      float* sum = lane[p % 16];
      for (int o = 0; o < width; ++o) sum[o] += rows[o];
    }
    for (int l = pixels % 16; l != 0 && l < 16; ++l) {
      for (int o = 0; o < width; ++o) lane[l][o] += 0.0f;
    }
  }
  for (int o = 0; o < width; ++o) {
#if defined(__AVX512F__)
    alignas(64) float v[16];
    for (int l = 0; l < 16; ++l) v[l] = lane[l][o];
    db[o] = _mm512_reduce_add_ps(_mm512_load_ps(v));
#else
    float sum = 0.0f;
    for (int l = 0; l < 16; ++l) sum += lane[l][o];
    db[o] = sum;
#endif
  }
}

}  // namespace

void Conv2d::backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                      float* scratch) {
  const int n = x.n();
  const int k = g_.col_rows();
  const int pixels = g_.out_h() * g_.out_w();
  const int cols = n * pixels;
  const Scratch at = scratch_layout(n);
  float* columns = scratch;
  float* dy_cm = scratch + at.out;
  float* dw = grads_.data();
  float* db = dw + static_cast<std::size_t>(g_.out_c) * k;
  const bool pointwise_one = g_.is_pointwise() && n == 1;
  if (direct_weight_grad_supported(g_, in_pm_)) {
    // dY pixel-major (N·P × O), through the fused ReLU: the direct weight-gradient kernel
    // reads each pixel's out_c values as vectors, and dColumnsᵀ = dY_pm · W below. It
    // arrives pixel-major when the next layer is a convolution taking pixel-major input;
    // else it is transposed here. The mask comes from the output rows of the direct forward
    // (y itself, or the out area), else from y during the transpose.
    const std::size_t floats = static_cast<std::size_t>(cols) * g_.out_c;
    const float* out_rows = out_pm_ ? y.data() : forward_is_direct() ? scratch + at.out : nullptr;
    float* dy_pm = scratch + at.dy_rows;
    // A pixel-major dY is read where it is; an NCHW one is transposed into dY_pm first.
    const float* src = out_pm_ ? dy.data() : dy_pm;
    for (int s = 0; !out_pm_ && s < n; ++s) {
      transpose(dy.sample(s), pixels, g_.out_c, pixels,
                dy_pm + static_cast<std::size_t>(s) * pixels * g_.out_c, g_.out_c,
                relu_ && out_rows == nullptr ? y.sample(s) : nullptr);
    }
    if (relu_ && out_rows != nullptr) {
      mask_rows(dy_pm, src, out_rows, floats);
    } else if (src != dy_pm) {
      std::copy_n(src, floats, dy_pm);
    }
    bias_grad(dy_pm, n, pixels, g_.out_c, db);
    conv_weight_grad_direct(g_, n, x.data(), in_pm_, dy_pm, dw, scratch + at.direct);
    if (dx == nullptr) return;
    // dColumnsᵀ = dY_pm · W, then col2im of each sample as soon as its rows are done. For a
    // pixel-major dX the columns of W go in (kernel row, kernel column, channel) order, so
    // each kernel tap's channels are contiguous and col2im adds whole vectors.
    const float* w = params_.data();
    if (in_pm_) {
      float* wp = scratch + at.w_perm;
      for (int o = 0; o < g_.out_c; ++o) {
        const float* src = w + static_cast<std::size_t>(o) * k;
        float* dst = wp + static_cast<std::size_t>(o) * k;
        for (int c = 0, t = 0; c < g_.in_c; ++c) {
          for (int ij = 0; ij < g_.kernel_h * g_.kernel_w; ++ij) dst[ij * g_.in_c + c] = src[t++];
        }
      }
      w = wp;
    }
    Col2imProgress progress{&g_, n, columns, dx->data(), 0, in_pm_};
    Epilogue then_col2im;
    then_col2im.rows_done = &col2im_finished_samples;
    then_col2im.rows_done_ctx = &progress;
    gemm(Trans::kNo, Trans::kNo, cols, k, g_.out_c, 1.0f, dy_pm, g_.out_c, w, k, 0.0f, columns, k,
         then_col2im);
    return;
  }
  // dY from NCHW to channel-major (O, N·P), through the fused ReLU (dY · [y > 0]); the
  // bias gradient is its row sums.
  for (int o = 0; o < g_.out_c; ++o) {
    db[o] = gather_grad_row(dy, relu_ ? &y : nullptr, static_cast<std::size_t>(o) * pixels, pixels,
                            dy_cm + static_cast<std::size_t>(o) * cols);
  }
  // dW = dY_cm · columnsᵀ   (O × K): with columnsᵀ packed straight from the image, or with
  // forward's columns.
  if (!pointwise_one && implicit_im2col_is_fast(g_)) {
    const Im2colInput in{&g_, n, x.data()};
    gemm(Trans::kNo, g_.out_c, k, cols, 1.0f, dy_cm, cols, im2col_panels_transposed(in), 0.0f, dw,
         k, Epilogue{});
  } else {
    // Forward's columns, unless the direct forward ran and left none.
    if (!pointwise_one && forward_is_direct()) im2col(g_, n, x.data(), columns);
    const float* b_mat = pointwise_one ? x.data() : columns;
    gemm(Trans::kNo, Trans::kYes, g_.out_c, k, cols, 1.0f, dy_cm, cols, b_mat, cols, 0.0f, dw, k);
  }
  if (dx == nullptr) return;
  // dColumns = Wᵀ · dY_cm, then scattered back to the input pixels.
  if (pointwise_one) {
    gemm(Trans::kYes, Trans::kNo, k, cols, g_.out_c, 1.0f, params_.data(), k, dy_cm, cols, 0.0f,
         dx->data(), cols);
    return;
  }
  // Pixel-major (dColumnsᵀ = dY_cmᵀ · W, N·P × K): each pixel's kernel rows are contiguous,
  // so col2im reads them in single loads and sums every input row in registers. col2im runs
  // on each sample as soon as the GEMM has finished its rows, while they are still in L2
  // (one pass afterwards read all N·P × K of them back from L3).
  Col2imProgress progress{&g_, n, columns, dx->data(), 0, false};
  Epilogue then_col2im;
  then_col2im.rows_done = &col2im_finished_samples;
  then_col2im.rows_done_ctx = &progress;
  gemm(Trans::kYes, Trans::kNo, cols, k, g_.out_c, 1.0f, dy_cm, cols, params_.data(), k, 0.0f,
       columns, k, then_col2im);
}

}  // namespace alvinn::nets
