#pragma once
// Naive direct convolution (forward and all gradients), in double precision, as the
// reference the im2col+GEMM Conv2d is checked against. Layouts as in nets/tensor.h and
// nets/conv2d.h (weights [o][c][i][j], then biases).

#include <vector>

#include "nets/im2col.h"

namespace alvinn::nets::testing {

// y[n][o][oh][ow] = b[o] + Σ_c,i,j w[o][c][i][j] · x[n][c][oh·s−p+i][ow·s−p+j].
inline std::vector<double> direct_conv_forward(const ConvGeometry& g, int batch,
                                               const std::vector<float>& x,
                                               const std::vector<float>& params) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t bias_at = static_cast<std::size_t>(g.out_c) * g.col_rows();
  std::vector<double> y(static_cast<std::size_t>(batch) * g.out_c * oh * ow);
  for (int n = 0; n < batch; ++n)
    for (int o = 0; o < g.out_c; ++o)
      for (int yy = 0; yy < oh; ++yy)
        for (int xx = 0; xx < ow; ++xx) {
          double acc = params[bias_at + o];
          for (int c = 0; c < g.in_c; ++c)
            for (int i = 0; i < g.kernel_h; ++i)
              for (int j = 0; j < g.kernel_w; ++j) {
                const int iy = yy * g.stride_h - g.pad_h + i;
                const int ix = xx * g.stride_w - g.pad_w + j;
                if (iy < 0 || iy >= g.in_h || ix < 0 || ix >= g.in_w) continue;
                acc += static_cast<double>(
                           params[((static_cast<std::size_t>(o) * g.in_c + c) * g.kernel_h + i) *
                                      g.kernel_w +
                                  j]) *
                       x[((static_cast<std::size_t>(n) * g.in_c + c) * g.in_h + iy) * g.in_w + ix];
              }
          y[((static_cast<std::size_t>(n) * g.out_c + o) * oh + yy) * ow + xx] = acc;
        }
  return y;
}

// Gradients of L = Σ dy·y: dx (like x) and dparams (like params).
inline void direct_conv_backward(const ConvGeometry& g, int batch, const std::vector<float>& x,
                                 const std::vector<float>& params, const std::vector<float>& dy,
                                 std::vector<double>& dx, std::vector<double>& dparams) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t bias_at = static_cast<std::size_t>(g.out_c) * g.col_rows();
  dx.assign(x.size(), 0.0);
  dparams.assign(params.size(), 0.0);
  for (int n = 0; n < batch; ++n)
    for (int o = 0; o < g.out_c; ++o)
      for (int yy = 0; yy < oh; ++yy)
        for (int xx = 0; xx < ow; ++xx) {
          const double d = dy[((static_cast<std::size_t>(n) * g.out_c + o) * oh + yy) * ow + xx];
          dparams[bias_at + o] += d;
          for (int c = 0; c < g.in_c; ++c)
            for (int i = 0; i < g.kernel_h; ++i)
              for (int j = 0; j < g.kernel_w; ++j) {
                const int iy = yy * g.stride_h - g.pad_h + i;
                const int ix = xx * g.stride_w - g.pad_w + j;
                if (iy < 0 || iy >= g.in_h || ix < 0 || ix >= g.in_w) continue;
                const std::size_t wi =
                    ((static_cast<std::size_t>(o) * g.in_c + c) * g.kernel_h + i) * g.kernel_w + j;
                const std::size_t xi =
                    ((static_cast<std::size_t>(n) * g.in_c + c) * g.in_h + iy) * g.in_w + ix;
                dparams[wi] += d * x[xi];
                dx[xi] += d * params[wi];
              }
        }
}

}  // namespace alvinn::nets::testing
