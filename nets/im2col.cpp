#include "nets/im2col.h"

#include <cstring>

#include "nets/backend.h"
#include "nets/col2im_loops.h"
#include "nets/compute.h"

namespace alvinn::nets {

bool ConvGeometry::valid() const {
  return in_c > 0 && in_h > 0 && in_w > 0 && out_c > 0 && kernel_h > 0 && kernel_w > 0 &&
         stride_h > 0 && stride_w > 0 && pad_h >= 0 && pad_w >= 0 && pad_h < kernel_h &&
         pad_w < kernel_w && in_h + 2 * pad_h >= kernel_h && in_w + 2 * pad_w >= kernel_w;
}

namespace {

// The output columns x whose input column x·stride − pad + j lies inside [0, in_w) form
// one interval [x0, x1); outside it is padding. Depends only on the kernel column j, so
// it is computed once per tap rather than once per output row.
void valid_columns(const ConvGeometry& g, int j, int ow, int& x0, int& x1) {
  const int lo = g.pad_w - j;  // x·stride ≥ pad − j
  x0 = lo > 0 ? (lo + g.stride_w - 1) / g.stride_w : 0;
  const int hi = g.in_w - 1 + g.pad_w - j;  // x·stride ≤ in_w − 1 + pad − j
  x1 = hi < 0 ? 0 : hi / g.stride_w + 1;
  if (x1 > ow) x1 = ow;
  if (x0 > x1) x0 = x1;
}

}  // namespace

void im2col(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
            float* columns) {
  const detail::Backend& be = cx.backend();
  if (be.im2col != nullptr && be.im2col(g, batch, input, columns)) return;
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t out_pixels = static_cast<std::size_t>(oh) * ow;
  const std::size_t cols = out_pixels * batch;
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  const int sw = g.stride_w;
  for (int c = 0; c < g.in_c; ++c) {
    for (int i = 0; i < g.kernel_h; ++i) {
      for (int j = 0; j < g.kernel_w; ++j) {
        float* row =
            columns + ((static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w + j) * cols;
        int x0 = 0, x1 = 0;
        valid_columns(g, j, ow, x0, x1);
        const int shift = j - g.pad_w;  // input column of output column x is x·sw + shift
        for (int n = 0; n < batch; ++n) {
          const float* plane = input + (static_cast<std::size_t>(n) * g.in_c + c) * in_plane;
          float* dst = row + n * out_pixels;
          for (int y = 0; y < oh; ++y) {
            const int iy = y * g.stride_h - g.pad_h + i;
            float* d = dst + static_cast<std::size_t>(y) * ow;
            if (iy < 0 || iy >= g.in_h) {
              std::memset(d, 0, sizeof(float) * ow);
              continue;
            }
            // Indices x·sw + shift for x in [x0, x1) are all inside the input row.
            const float* src = plane + static_cast<std::size_t>(iy) * g.in_w;
            for (int x = 0; x < x0; ++x) d[x] = 0.0f;
            if (sw == 1) {
              std::memcpy(d + x0, src + (x0 + shift), sizeof(float) * (x1 - x0));
            } else {
              for (int x = x0; x < x1; ++x) d[x] = src[x * sw + shift];
            }
            for (int x = x1; x < ow; ++x) d[x] = 0.0f;
          }
        }
      }
    }
  }
}

void col2im(const Compute& cx, const ConvGeometry& g, int batch, const float* columns,
            float* input_grad) {
  const detail::Backend& be = cx.backend();
  if (be.col2im != nullptr && be.col2im(g, batch, columns, input_grad)) return;
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t out_pixels = static_cast<std::size_t>(oh) * ow;
  const std::size_t cols = out_pixels * batch;
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  const int sw = g.stride_w;
  std::memset(input_grad, 0, sizeof(float) * in_plane * g.in_c * batch);
  for (int c = 0; c < g.in_c; ++c) {
    for (int i = 0; i < g.kernel_h; ++i) {
      for (int j = 0; j < g.kernel_w; ++j) {
        const float* row =
            columns + ((static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w + j) * cols;
        int x0 = 0, x1 = 0;
        valid_columns(g, j, ow, x0, x1);
        const int shift = j - g.pad_w;
        for (int n = 0; n < batch; ++n) {
          float* plane = input_grad + (static_cast<std::size_t>(n) * g.in_c + c) * in_plane;
          const float* src = row + n * out_pixels;
          for (int y = 0; y < oh; ++y) {
            const int iy = y * g.stride_h - g.pad_h + i;
            if (iy < 0 || iy >= g.in_h) continue;
            // Only indices x·sw + shift with x in [x0, x1) are touched: all inside the row.
            float* dst = plane + static_cast<std::size_t>(iy) * g.in_w;
            const float* s = src + static_cast<std::size_t>(y) * ow;
            for (int x = x0; x < x1; ++x) dst[x * sw + shift] += s[x];
          }
        }
      }
    }
  }
}

void col2im_pixel_major_to_pixel_major(const Compute& cx, const ConvGeometry& g, int batch,
                                       const float* rows, float* input_grad) {
  const detail::Backend& be = cx.backend();
  if (be.col2im_pixel_major_to_pixel_major != nullptr &&
      be.col2im_pixel_major_to_pixel_major(g, batch, rows, input_grad)) {
    return;
  }
  col2im_pixel_major_to_pixel_major_loop(g, batch, rows, input_grad,
                                         [](float* dst, const float* src, int c) {
                                           for (int q = 0; q < c; ++q) dst[q] += src[q];
                                         });
}

void col2im_pixel_major(const Compute& cx, const ConvGeometry& g, int batch, const float* rows,
                        float* input_grad) {
  const detail::Backend& be = cx.backend();
  if (be.col2im_pixel_major != nullptr && be.col2im_pixel_major(g, batch, rows, input_grad)) {
    return;
  }
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t k = g.col_rows();
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  std::memset(input_grad, 0, sizeof(float) * in_plane * g.in_c * batch);
  for (int n = 0; n < batch; ++n) {
    float* sample = input_grad + static_cast<std::size_t>(n) * g.in_c * in_plane;
    for (int y = 0; y < oh; ++y) {
      for (int x = 0; x < ow; ++x) {
        const float* r = rows + ((static_cast<std::size_t>(n) * oh + y) * ow + x) * k;
        // Kernel columns [j0, j1) land inside the input row (input column ix0 + j).
        const int ix0 = x * g.stride_w - g.pad_w;
        const int j0 = ix0 < 0 ? -ix0 : 0;
        const int j1 = g.in_w - ix0 < g.kernel_w ? g.in_w - ix0 : g.kernel_w;
        for (int c = 0; c < g.in_c; ++c) {
          for (int i = 0; i < g.kernel_h; ++i) {
            const int iy = y * g.stride_h - g.pad_h + i;
            if (iy < 0 || iy >= g.in_h) continue;
            float* dst = sample + c * in_plane + static_cast<std::size_t>(iy) * g.in_w;
            const float* t = r + (static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w;
            for (int j = j0; j < j1; ++j) dst[ix0 + j] += t[j];
          }
        }
      }
    }
  }
}

}  // namespace alvinn::nets
