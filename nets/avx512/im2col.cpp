// The AVX-512 im2col/col2im paths for short rows (nets/short_rows.h), and the pixel-major to
// pixel-major col2im in whole vectors of channels. Same values and summation orders as the
// portable loops of nets/im2col.cpp (the contracts are in nets/im2col.h).

#include "nets/avx512/kernels.h"
#include "nets/avx512/simd.h"
#include "nets/col2im_loops.h"
#include "nets/short_rows.h"

namespace alvinn::nets::avx512 {
namespace {

// AVX-512: one input row fits in two zmm registers and one output row in one, so the out_w
// strided reads of kernel column j are a single two-source permute, with the padding masked
// to zero; col2im's scatter-add is the inverse permute. This replaces per-element loops of
// 3–14 elements, where loop overhead was most of the time.

// Adds the lanes of `v` permuted by index[0]/index[1] into the two halves (lo: input lanes
// 0–15, hi: 16–31) of one input row, where valid; `hi` only when the row has two halves.
inline void add_permuted(__m512& lo, __m512& hi, bool two_halves, const __m512i (&index)[2],
                         const __mmask16 (&valid)[2], __m512 v) {
  lo = _mm512_mask_add_ps(lo, valid[0], lo, _mm512_permutexvar_ps(index[0], v));
  if (two_halves) hi = _mm512_mask_add_ps(hi, valid[1], hi, _mm512_permutexvar_ps(index[1], v));
}

// Per kernel column j: output lane x reads input lane index[j][x] (of the row's 32), valid
// where that is inside the row.
struct RowGather {
  __m512i index[kShortRowTaps];
  __mmask16 valid[kShortRowTaps];
};

RowGather row_gather(const ConvGeometry& g) {
  RowGather r;
  const int ow = g.out_w();
  for (int j = 0; j < g.kernel_w; ++j) {
    alignas(64) int idx[16] = {};
    unsigned mask = 0;
    for (int x = 0; x < ow; ++x) {
      const int q = x * g.stride_w - g.pad_w + j;
      if (q >= 0 && q < g.in_w) {
        idx[x] = q;
        mask |= 1u << x;
      }
    }
    r.index[j] = _mm512_load_si512(idx);
    r.valid[j] = static_cast<__mmask16>(mask);
  }
  return r;
}

// The inverse for col2im: input lane q (half h: q = 16h .. 16h+15) receives output lane
// index[h][j][q − 16h], where valid.
struct RowScatter {
  __m512i index[2][kShortRowTaps];
  __mmask16 valid[2][kShortRowTaps];
};

RowScatter row_scatter(const ConvGeometry& g) {
  RowScatter r;
  const int ow = g.out_w();
  for (int h = 0; h < 2; ++h) {
    for (int j = 0; j < g.kernel_w; ++j) {
      alignas(64) int idx[16] = {};
      unsigned mask = 0;
      for (int l = 0; l < 16; ++l) {
        const int q = 16 * h + l;
        const int t = q + g.pad_w - j;  // = x·stride
        if (q < g.in_w && t >= 0 && t % g.stride_w == 0 && t / g.stride_w < ow) {
          idx[l] = t / g.stride_w;
          mask |= 1u << l;
        }
      }
      r.index[h][j] = _mm512_load_si512(idx);
      r.valid[h][j] = static_cast<__mmask16>(mask);
    }
  }
  return r;
}

void im2col_short_rows(const ConvGeometry& g, int batch, const float* input, float* columns) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t out_pixels = static_cast<std::size_t>(oh) * ow;
  const std::size_t cols = out_pixels * batch;
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  const RowGather gather = row_gather(g);
  const __mmask16 load_lo = lanes(g.in_w), load_hi = lanes(g.in_w - 16), store = lanes(ow);
  const __m512 zero = _mm512_setzero_ps();
  for (int c = 0; c < g.in_c; ++c) {
    for (int i = 0; i < g.kernel_h; ++i) {
      float* rows = columns + (static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w * cols;
      for (int n = 0; n < batch; ++n) {
        const float* plane = input + (static_cast<std::size_t>(n) * g.in_c + c) * in_plane;
        for (int y = 0; y < oh; ++y) {
          float* d = rows + n * out_pixels + static_cast<std::size_t>(y) * ow;
          const int iy = y * g.stride_h - g.pad_h + i;
          if (iy < 0 || iy >= g.in_h) {
            for (int j = 0; j < g.kernel_w; ++j) _mm512_mask_storeu_ps(d + j * cols, store, zero);
            continue;
          }
          const float* src = plane + static_cast<std::size_t>(iy) * g.in_w;
          const __m512 lo = _mm512_maskz_loadu_ps(load_lo, src);
          const __m512 hi = _mm512_maskz_loadu_ps(load_hi, src + 16);
          for (int j = 0; j < g.kernel_w; ++j) {
            const __m512 v = _mm512_maskz_permutex2var_ps(gather.valid[j], lo, gather.index[j], hi);
            _mm512_mask_storeu_ps(d + j * cols, store, v);
          }
        }
      }
    }
  }
}

void col2im_short_rows(const ConvGeometry& g, int batch, const float* columns, float* input_grad) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t out_pixels = static_cast<std::size_t>(oh) * ow;
  const std::size_t cols = out_pixels * batch;
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  const RowScatter scatter = row_scatter(g);
  const __mmask16 row_lo = lanes(g.in_w), row_hi = lanes(g.in_w - 16), load = lanes(ow);
  const bool two_halves = g.in_w > 16;
  // Each input row is summed in registers from zero and stored once: no memset, and no
  // re-reading a row just written (a masked load overlapping a masked store in flight
  // stalls until the store retires). Terms arrive in kernel-row, then kernel-column order,
  // as in the scalar loop below (only one output row y and column x reach a pixel per tap).
  for (int n = 0; n < batch; ++n) {
    for (int c = 0; c < g.in_c; ++c) {
      float* plane = input_grad + (static_cast<std::size_t>(n) * g.in_c + c) * in_plane;
      const float* sample_cols =
          columns + static_cast<std::size_t>(c) * g.kernel_h * g.kernel_w * cols + n * out_pixels;
      for (int iy = 0; iy < g.in_h; ++iy) {
        __m512 lo = _mm512_setzero_ps();
        __m512 hi = _mm512_setzero_ps();
        for (int i = 0; i < g.kernel_h; ++i) {
          const int t = iy + g.pad_h - i;  // = y·stride
          if (t < 0 || t % g.stride_h != 0 || t / g.stride_h >= oh) continue;
          const float* s = sample_cols + static_cast<std::size_t>(i) * g.kernel_w * cols +
                           static_cast<std::size_t>(t / g.stride_h) * ow;
          for (int j = 0; j < g.kernel_w; ++j) {
            const __m512i index[2] = {scatter.index[0][j], scatter.index[1][j]};
            const __mmask16 valid[2] = {scatter.valid[0][j], scatter.valid[1][j]};
            add_permuted(lo, hi, two_halves, index, valid,
                         _mm512_maskz_loadu_ps(load, s + j * cols));
          }
        }
        float* dst = plane + static_cast<std::size_t>(iy) * g.in_w;
        _mm512_mask_storeu_ps(dst, row_lo, lo);
        if (two_halves) _mm512_mask_storeu_ps(dst + 16, row_hi, hi);
      }
    }
  }
}

// The inverse placement for col2im_pixel_major: input lane q (half h) of a row receives
// lane index[h][x][q − 16h] of the kernel row read for output column x, where valid.
struct RowPlace {
  __m512i index[2][kShortRowOut];
  __mmask16 valid[2][kShortRowOut];
};

RowPlace row_place(const ConvGeometry& g) {
  RowPlace r;
  const int ow = g.out_w();
  for (int h = 0; h < 2; ++h) {
    for (int x = 0; x < ow; ++x) {
      alignas(64) int idx[16] = {};
      unsigned mask = 0;
      for (int l = 0; l < 16; ++l) {
        const int q = 16 * h + l;
        const int j = q - (x * g.stride_w - g.pad_w);
        if (q < g.in_w && j >= 0 && j < g.kernel_w) {
          idx[l] = j;
          mask |= 1u << l;
        }
      }
      r.index[h][x] = _mm512_load_si512(idx);
      r.valid[h][x] = static_cast<__mmask16>(mask);
    }
  }
  return r;
}

// Input rows of kChannels consecutive channels (same sample, same row iy) summed side by
// side: the rows' sums are independent chains of adds, which one row alone left waiting on
// the add latency. Each row's terms still arrive in the order described below.
template <int kChannels>
void col2im_rows(const ConvGeometry& g, const RowPlace& place, const float* sample_rows, int c,
                 int iy, float* sample_grad) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t k = g.col_rows();
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  const std::size_t channel_taps = static_cast<std::size_t>(g.kernel_h) * g.kernel_w;
  const __mmask16 row_lo = lanes(g.in_w), row_hi = lanes(g.in_w - 16), load = lanes(g.kernel_w);
  const bool two_halves = g.in_w > 16;
  __m512 lo[kChannels], hi[kChannels];
#pragma GCC unroll 8
  for (int d = 0; d < kChannels; ++d) lo[d] = hi[d] = _mm512_setzero_ps();
  for (int y = 0; y < oh; ++y) {
    const int i = iy + g.pad_h - y * g.stride_h;
    if (i < 0 || i >= g.kernel_h) continue;
    const float* r = sample_rows + static_cast<std::size_t>(y) * ow * k +
                     (static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w;
    for (int x = 0; x < ow; ++x, r += k) {
      const __m512i index[2] = {place.index[0][x], place.index[1][x]};
      const __mmask16 valid[2] = {place.valid[0][x], place.valid[1][x]};
#pragma GCC unroll 8
      for (int d = 0; d < kChannels; ++d) {
        add_permuted(lo[d], hi[d], two_halves, index, valid,
                     _mm512_maskz_loadu_ps(load, r + d * channel_taps));
      }
    }
  }
#pragma GCC unroll 8
  for (int d = 0; d < kChannels; ++d) {
    float* dst = sample_grad + (c + d) * in_plane + static_cast<std::size_t>(iy) * g.in_w;
    _mm512_mask_storeu_ps(dst, row_lo, lo[d]);
    if (two_halves) _mm512_mask_storeu_ps(dst + 16, row_hi, hi[d]);
  }
}

void col2im_pixel_major_short_rows(const ConvGeometry& g, int batch, const float* rows,
                                   float* input_grad) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t k = g.col_rows();
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  const RowPlace place = row_place(g);
  // Each input row is summed in registers from zero and stored once (no memset, no re-reading
  // a row just written: a masked load overlapping a masked store in flight stalls). One
  // output pixel's kernel row (kernel_w taps) is one contiguous load, placed by a permute.
  // Terms arrive in increasing output row, then output column, as in the scalar loop.
  constexpr int kGroup = 4;
  for (int n = 0; n < batch; ++n) {
    const float* sample_rows = rows + static_cast<std::size_t>(n) * oh * ow * k;
    float* sample_grad = input_grad + static_cast<std::size_t>(n) * g.in_c * in_plane;
    int c = 0;
    for (; c + kGroup <= g.in_c; c += kGroup) {
      for (int iy = 0; iy < g.in_h; ++iy) {
        col2im_rows<kGroup>(g, place, sample_rows, c, iy, sample_grad);
      }
    }
    for (; c < g.in_c; ++c) {
      for (int iy = 0; iy < g.in_h; ++iy) col2im_rows<1>(g, place, sample_rows, c, iy, sample_grad);
    }
  }
}

// dst[0:c] += src[0:c]: whole vectors of 16 channels, then one masked rest.
inline void add_channels(float* dst, const float* src, int c) {
  int q = 0;
  for (; q + 16 <= c; q += 16) {
    _mm512_storeu_ps(dst + q, _mm512_add_ps(_mm512_loadu_ps(dst + q), _mm512_loadu_ps(src + q)));
  }
  if (q < c) {
    const __mmask16 m = lanes(c - q);
    _mm512_mask_storeu_ps(
        dst + q, m,
        _mm512_add_ps(_mm512_maskz_loadu_ps(m, dst + q), _mm512_maskz_loadu_ps(m, src + q)));
  }
}

}  // namespace

bool im2col(const ConvGeometry& g, int batch, const float* input, float* columns) {
  if (!short_rows(g)) return false;
  im2col_short_rows(g, batch, input, columns);
  return true;
}

bool col2im(const ConvGeometry& g, int batch, const float* columns, float* input_grad) {
  if (!short_rows(g)) return false;
  col2im_short_rows(g, batch, columns, input_grad);
  return true;
}

bool col2im_pixel_major(const ConvGeometry& g, int batch, const float* rows, float* input_grad) {
  if (!short_rows(g)) return false;
  col2im_pixel_major_short_rows(g, batch, rows, input_grad);
  return true;
}

bool col2im_pixel_major_to_pixel_major(const ConvGeometry& g, int batch, const float* rows,
                                       float* input_grad) {
  col2im_pixel_major_to_pixel_major_loop(
      g, batch, rows, input_grad,
      [](float* dst, const float* src, int c) { add_channels(dst, src, c); });
  return true;
}

}  // namespace alvinn::nets::avx512
