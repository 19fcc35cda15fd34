#include "nets/conv2d.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/error.h"
#include "nets/backend.h"
#include "nets/conv_direct.h"
#include "nets/gemm.h"
#include "nets/im2col_pack.h"
#include "nets/relu_select.h"
#include "nets/transpose.h"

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

std::uint64_t Conv2d::forward_macs() const {
  return static_cast<std::uint64_t>(g_.out_c) * g_.col_rows() * g_.out_h() * g_.out_w();
}

bool Conv2d::nchw_weight_grad_packed(const Compute& cx) const {
  return direct_weight_grad_supported(cx, g_) || implicit_im2col_is_fast(cx, g_);
}

bool Conv2d::forward_is_direct(const Compute& cx, bool input_pixel_major) const {
  if (input_pixel_major) return true;  // accepts() checked it
  // Direct where the kernel applies, except when dW reads the forward's columns (neither
  // the direct kernel nor implicit panels take it) and the backend's GEMM on stored columns
  // sums in other orders than its packed path (AVX-512's in-place kernels): then the forward
  // materialises the columns, shares them with dW and keeps the GEMM's results. Where the
  // stored GEMM sums as the packed path (AVX2), the direct forward gives the same bits and
  // the backward builds the columns itself.
  return direct_forward_supported(cx, g_) &&
         (nchw_weight_grad_packed(cx) || cx.backend().stored_products_have_packed_bits);
}

bool Conv2d::accepts(Layout input, const Compute& cx) const {
  if (input == Layout::kNchw) return true;
  return direct_forward_supported(cx, g_) && direct_weight_grad_supported(cx, g_, true) &&
         nchw_weight_grad_packed(cx);
}

bool Conv2d::produces(Layout output, Layout input, const Compute& cx) const {
  if (output == Layout::kNchw) return true;
  const bool in_pm = input == Layout::kPixelMajor;
  return forward_is_direct(cx, in_pm) && direct_weight_grad_supported(cx, g_, in_pm);
}

std::unique_ptr<LayerPlan> Conv2d::plan(const PlanRequest& request) const {
  const Compute& cx = request.compute;
  ALVINN_CHECK(request.batch >= 1 && accepts(request.input, cx) &&
               produces(request.output, request.input, cx));
  const bool in_pm = request.input == Layout::kPixelMajor;
  const bool out_pm = request.output == Layout::kPixelMajor;
  auto p = std::make_unique<ConvPlan>();
  p->input = request.input;
  p->output = request.output;
  const bool implicit = implicit_im2col_is_fast(cx, g_);
  const bool direct_forward = forward_is_direct(cx, in_pm);
  const bool direct_weight_grad = direct_weight_grad_supported(cx, g_, in_pm);
  p->forward = direct_forward ? ConvPlan::Forward::kDirect
               : implicit     ? ConvPlan::Forward::kImplicit
                              : ConvPlan::Forward::kColumns;
  p->weight_grad = direct_weight_grad ? ConvPlan::WeightGrad::kDirect
                   : implicit         ? ConvPlan::WeightGrad::kImplicit
                                      : ConvPlan::WeightGrad::kColumns;
  p->mask_from_rows = out_pm || direct_forward;
  // Each area starts on a 64-byte boundary (the direct kernels' buffers need it).
  const auto round = [](std::size_t floats) { return (floats + 15) / 16 * 16; };
  const std::size_t cols = static_cast<std::size_t>(request.batch) * g_.out_h() * g_.out_w();
  const std::size_t out = static_cast<std::size_t>(g_.out_c) * cols;
  p->out = round(static_cast<std::size_t>(g_.col_rows()) * cols);
  p->dy_rows = p->out + round(out);
  p->w_perm = p->dy_rows + (direct_weight_grad ? round(out) : 0);
  p->direct = p->w_perm + (in_pm ? round(static_cast<std::size_t>(g_.out_c) * g_.col_rows()) : 0);
  std::size_t direct = 0;
  if (direct_forward) direct = conv_forward_direct_scratch(cx, g_);
  direct = std::max(direct, conv_weight_grad_direct_scratch(cx, g_, request.batch, in_pm));
  p->scratch_floats = p->direct + round(direct);
  return p;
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

// Row o of the channel-major gradient: dY of every sample's plane o, through the fused ReLU
// (dY · [y > 0]) when y is given; returns the row's sum (the bias gradient), in the
// backend's order (AVX-512: 16 lanes; portable: one chain of adds in pixel order).
float gather_grad_row(const Compute& cx, const float* dy, const float* y, std::ptrdiff_t stride,
                      int samples, int pixels, float* dst) {
  const detail::Backend& be = cx.backend();
  if (be.gather_grad_row != nullptr) return be.gather_grad_row(dy, y, stride, samples, pixels, dst);
  float sum = 0.0f;
  for (int s = 0; s < samples; ++s) {
    const float* src = dy + s * stride;
    const float* ys = y != nullptr ? y + s * stride : nullptr;
    float* d = dst + static_cast<std::ptrdiff_t>(s) * pixels;
    for (int p = 0; p < pixels; ++p) {
      d[p] = ys == nullptr ? src[p] : detail::keep_where_positive(src[p], ys[p]);
      sum += d[p];
    }
  }
  return sum;
}

// Channel-major (O, N·P) → NCHW (N, O, P).
void channel_major_to_nchw(const Compute& cx, const float* cm, int batch, int channels, int pixels,
                           float* y) {
  const detail::Backend& be = cx.backend();
  if (be.channel_major_to_nchw != nullptr) {
    be.channel_major_to_nchw(cm, batch, channels, pixels, y);
    return;
  }
  const std::size_t cols = static_cast<std::size_t>(batch) * pixels;
  for (int s = 0; s < batch; ++s) {
    for (int o = 0; o < channels; ++o) {
      std::memcpy(y + (static_cast<std::size_t>(s) * channels + o) * pixels,
                  cm + o * cols + static_cast<std::size_t>(s) * pixels, sizeof(float) * pixels);
    }
  }
}

// The samples of a pixel-major column gradient whose rows the GEMM has finished, and how
// far col2im has got through them.
struct Col2imProgress {
  const Compute* cx;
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
    col2im_pixel_major_to_pixel_major(*s.cx, g, finished - s.done, rows, dx);
  } else {
    col2im_pixel_major(*s.cx, g, finished - s.done, rows, dx);
  }
  s.done = finished;
}

// The pixel-major gradient through the fused ReLU: dst = src · [keep > 0], keep being the
// layer's output rows in the same layout (dst may be src).
void mask_rows(float* dst, const float* src, const float* keep, std::size_t floats) {
  for (std::size_t i = 0; i < floats; ++i) dst[i] = detail::keep_where_positive(src[i], keep[i]);
}

}  // namespace

void Conv2d::forward(const LayerContext& ctx, const Tensor& x, Tensor& y) const {
  const Compute& cx = ctx.compute;
  const auto& plan = static_cast<const ConvPlan&>(ctx.plan);
  const int n = x.n();
  const int k = g_.col_rows();
  const int pixels = g_.out_h() * g_.out_w();
  const int cols = n * pixels;
  float* columns = ctx.scratch;
  float* out_area = ctx.scratch + plan.out;
  const float* w = params_.data();
  const float* bias = w + static_cast<std::size_t>(g_.out_c) * k;
  const bool out_pm = plan.output == Layout::kPixelMajor;
  if (plan.forward == ConvPlan::Forward::kDirect) {
    // The direct kernel: the image read in place, no column panels. Its pixel-major rows
    // are the output itself when the next layer takes them, else they stay in the out
    // area (the backward's ReLU mask) and y gets the NCHW copy.
    conv_forward_direct(cx, g_, n, x.data(), plan.input == Layout::kPixelMajor, w, bias, relu_,
                        out_pm ? y.data() : out_area, out_pm ? nullptr : y.data(),
                        ctx.scratch + plan.direct);
    return;
  }
  // Bias (one per output channel = row of C) and ReLU ride in the GEMM's final write.
  Epilogue epilogue;
  epilogue.row_bias = bias;
  epilogue.activation = relu_ ? Activation::kRelu : Activation::kNone;
  // For one sample, channel-major (O, P) is NCHW already: the GEMM writes y directly.
  float* c = n == 1 ? y.data() : out_area;
  if (g_.is_pointwise() && n == 1) {
    // A pointwise convolution of one sample reads the input as its own column matrix.
    gemm(cx, Trans::kNo, Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, x.data(), cols, 0.0f, c, cols,
         epilogue);
  } else if (plan.forward == ConvPlan::Forward::kImplicit) {
    // The GEMM's B panels built straight from the image: the column matrix is never stored.
    const Im2colInput in{&g_, n, x.data()};
    gemm(cx, Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, im2col_panels(cx, in), 0.0f, c, cols,
         epilogue);
  } else {
    // Geometry the implicit panels have no vector path for (input rows > 32 floats, kernels
    // one tap wide, backends without them): materialised columns, shared with the
    // backward's dW (unless the direct kernel takes that).
    im2col(cx, g_, n, x.data(), columns);
    gemm(cx, Trans::kNo, Trans::kNo, g_.out_c, cols, k, 1.0f, w, k, columns, cols, 0.0f, c, cols,
         epilogue);
  }
  if (n > 1) channel_major_to_nchw(cx, out_area, n, g_.out_c, pixels, y.data());
}

void Conv2d::backward(const LayerContext& ctx, const Tensor& x, const Tensor& y, const Tensor& dy,
                      Tensor* dx) const {
  const Compute& cx = ctx.compute;
  const auto& plan = static_cast<const ConvPlan&>(ctx.plan);
  const int n = x.n();
  const int k = g_.col_rows();
  const int pixels = g_.out_h() * g_.out_w();
  const int cols = n * pixels;
  float* columns = ctx.scratch;
  float* dw = ctx.grads.data();
  float* db = dw + static_cast<std::size_t>(g_.out_c) * k;
  const bool in_pm = plan.input == Layout::kPixelMajor;
  const bool out_pm = plan.output == Layout::kPixelMajor;
  const bool pointwise_one = g_.is_pointwise() && n == 1;
  if (plan.weight_grad == ConvPlan::WeightGrad::kDirect) {
    // dY pixel-major (N·P × O), through the fused ReLU: the direct weight-gradient kernel
    // reads each pixel's out_c values as vectors, and dColumnsᵀ = dY_pm · W below. It
    // arrives pixel-major when the next layer is a convolution taking pixel-major input;
    // else it is transposed here. The mask comes from the output rows of the direct forward
    // (y itself, or the out area), else from y during the transpose.
    const std::size_t floats = static_cast<std::size_t>(cols) * g_.out_c;
    const float* out_rows = out_pm ? y.data() : ctx.scratch + plan.out;
    float* dy_pm = ctx.scratch + plan.dy_rows;
    // A pixel-major dY is read where it is; an NCHW one is transposed into dY_pm first.
    const float* src = out_pm ? dy.data() : dy_pm;
    for (int s = 0; !out_pm && s < n; ++s) {
      transpose(cx, dy.sample(s), pixels, g_.out_c, pixels,
                dy_pm + static_cast<std::size_t>(s) * pixels * g_.out_c, g_.out_c,
                relu_ && !plan.mask_from_rows ? y.sample(s) : nullptr);
    }
    if (relu_ && plan.mask_from_rows) {
      mask_rows(dy_pm, src, out_rows, floats);
    } else if (src != dy_pm) {
      std::copy_n(src, floats, dy_pm);
    }
    cx.backend().bias_grad_pixel_major(dy_pm, n, pixels, g_.out_c, db);
    conv_weight_grad_direct(cx, g_, n, x.data(), in_pm, dy_pm, dw, ctx.scratch + plan.direct);
    if (dx == nullptr) return;
    // dColumnsᵀ = dY_pm · W, then col2im of each sample as soon as its rows are done. For a
    // pixel-major dX the columns of W go in (kernel row, kernel column, channel) order, so
    // each kernel tap's channels are contiguous and col2im adds whole vectors.
    const float* w = params_.data();
    if (in_pm) {
      float* wp = ctx.scratch + plan.w_perm;
      for (int o = 0; o < g_.out_c; ++o) {
        const float* row = w + static_cast<std::size_t>(o) * k;
        float* dst = wp + static_cast<std::size_t>(o) * k;
        for (int c = 0, t = 0; c < g_.in_c; ++c) {
          for (int ij = 0; ij < g_.kernel_h * g_.kernel_w; ++ij) dst[ij * g_.in_c + c] = row[t++];
        }
      }
      w = wp;
    }
    Col2imProgress progress{&cx, &g_, n, columns, dx->data(), 0, in_pm};
    Epilogue then_col2im;
    then_col2im.rows_done = &col2im_finished_samples;
    then_col2im.rows_done_ctx = &progress;
    gemm(cx, Trans::kNo, Trans::kNo, cols, k, g_.out_c, 1.0f, dy_pm, g_.out_c, w, k, 0.0f, columns,
         k, then_col2im);
    return;
  }
  // dY from NCHW to channel-major (O, N·P), through the fused ReLU (dY · [y > 0]); the
  // bias gradient is its row sums.
  float* dy_cm = ctx.scratch + plan.out;
  for (int o = 0; o < g_.out_c; ++o) {
    const std::size_t at = static_cast<std::size_t>(o) * pixels;
    db[o] = gather_grad_row(cx, dy.data() + at, relu_ ? y.data() + at : nullptr, dy.sample_size(),
                            n, pixels, dy_cm + static_cast<std::size_t>(o) * cols);
  }
  // dW = dY_cm · columnsᵀ   (O × K): with columnsᵀ packed straight from the image, or with
  // the column matrix (the forward's, or built here after a direct forward).
  if (!pointwise_one && plan.weight_grad == ConvPlan::WeightGrad::kImplicit) {
    const Im2colInput in{&g_, n, x.data()};
    gemm(cx, Trans::kNo, g_.out_c, k, cols, 1.0f, dy_cm, cols, im2col_panels_transposed(cx, in),
         0.0f, dw, k, Epilogue{});
  } else {
    if (!pointwise_one && plan.forward == ConvPlan::Forward::kDirect) {
      im2col(cx, g_, n, x.data(), columns);
    }
    const float* b_mat = pointwise_one ? x.data() : columns;
    gemm(cx, Trans::kNo, Trans::kYes, g_.out_c, k, cols, 1.0f, dy_cm, cols, b_mat, cols, 0.0f, dw,
         k);
  }
  if (dx == nullptr) return;
  // dColumns = Wᵀ · dY_cm, then scattered back to the input pixels.
  if (pointwise_one) {
    gemm(cx, Trans::kYes, Trans::kNo, k, cols, g_.out_c, 1.0f, params_.data(), k, dy_cm, cols, 0.0f,
         dx->data(), cols);
    return;
  }
  // Pixel-major (dColumnsᵀ = dY_cmᵀ · W, N·P × K): each pixel's kernel rows are contiguous,
  // so col2im reads them in single loads and sums every input row in registers. col2im runs
  // on each sample as soon as the GEMM has finished its rows, while they are still in L2
  // (one pass afterwards read all N·P × K of them back from L3).
  Col2imProgress progress{&cx, &g_, n, columns, dx->data(), 0, false};
  Epilogue then_col2im;
  then_col2im.rows_done = &col2im_finished_samples;
  then_col2im.rows_done_ctx = &progress;
  gemm(cx, Trans::kYes, Trans::kNo, cols, k, g_.out_c, 1.0f, dy_cm, cols, params_.data(), k, 0.0f,
       columns, k, then_col2im);
}

}  // namespace alvinn::nets
