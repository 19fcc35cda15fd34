#include "nets/im2col.h"

#include <algorithm>
#include <cstring>

#include "nets/avx2_lanes.h"

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif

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

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))

// Short rows (in_w ≤ 32, out_w ≤ 16, kernel_w ≤ 16; every layer of the driving CNN), which
// the vector paths below take.
constexpr int kShortRowIn = 32;
constexpr int kShortRowOut = 16;
constexpr int kShortRowTaps = 16;

bool short_rows(const ConvGeometry& g) {
  return g.in_w <= kShortRowIn && g.out_w() <= kShortRowOut && g.kernel_w <= kShortRowTaps;
}

#endif

#if defined(__AVX512F__)

// AVX-512: one input row fits in two zmm registers and one output row in one, so the out_w
// strided reads of kernel column j are a single two-source permute, with the padding masked
// to zero; col2im's scatter-add is the inverse permute. This replaces per-element loops of
// 3–14 elements, where loop overhead was most of the time.

inline __mmask16 lanes(int count) {
  return count <= 0 ? 0 : count >= 16 ? 0xffff : static_cast<__mmask16>((1u << count) - 1u);
}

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

#endif  // __AVX512F__

#if !defined(__AVX512F__) && defined(__AVX2__) && defined(__FMA__)

// AVX2 short rows (the same geometries as above): an input row of ≤ 32 floats is four ymm
// quarters of 8, an output row of ≤ 16 two halves. Output lane x of kernel column j reads
// input float q = x·stride − pad + j, lane q mod 8 of quarter q / 8: one permute per quarter
// a half reads from, blended in where valid (padding stays zero).

using detail::first_lanes;
using detail::store_first;

struct RowGather {
  __m256i index[kShortRowTaps][2];   // [j][half]: q mod 8 per lane
  __m256 take[kShortRowTaps][2][4];  // [j][half][quarter]: lanes reading that quarter, if valid
};

void row_gather(const ConvGeometry& g, RowGather& r) {
  const int ow = g.out_w();
  for (int j = 0; j < g.kernel_w; ++j) {
    for (int h = 0; h < 2; ++h) {
      alignas(32) int idx[8] = {};
      alignas(32) int take[4][8] = {};
      for (int l = 0; l < 8; ++l) {
        const int x = 8 * h + l;
        const int q = x * g.stride_w - g.pad_w + j;
        if (x >= ow || q < 0 || q >= g.in_w) continue;
        idx[l] = q % 8;
        take[q / 8][l] = -1;
      }
      r.index[j][h] = _mm256_load_si256(reinterpret_cast<const __m256i*>(idx));
      for (int k = 0; k < 4; ++k) {
        r.take[j][h][k] =
            _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(take[k])));
      }
    }
  }
}

// kQuarters input quarters (in_w ≤ 8·kQuarters), kHalves output halves (out_w ≤ 8·kHalves):
// the loops unrolled so the row stays in registers; a quarter no lane reads blends nothing.
template <int kQuarters, int kHalves>
void im2col_short_rows_fixed(const ConvGeometry& g, const RowGather& gather, int batch,
                             const float* input, float* columns) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t out_pixels = static_cast<std::size_t>(oh) * ow;
  const std::size_t cols = out_pixels * batch;
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  const int tail[2] = {std::min(ow, 8), ow - 8};
  const __m256i last_quarter = first_lanes(g.in_w - 8 * (kQuarters - 1));
  const __m256 zero = _mm256_setzero_ps();
  for (int c = 0; c < g.in_c; ++c) {
    for (int i = 0; i < g.kernel_h; ++i) {
      float* rows = columns + (static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w * cols;
      for (int n = 0; n < batch; ++n) {
        const float* plane = input + (static_cast<std::size_t>(n) * g.in_c + c) * in_plane;
        for (int y = 0; y < oh; ++y) {
          float* d = rows + n * out_pixels + static_cast<std::size_t>(y) * ow;
          // Whole-vector stores may run past the row into the next rows of the same kernel
          // column, which are written after it; only stores that would leave the kernel
          // column's rows are masked.
          const std::size_t at = n * out_pixels + static_cast<std::size_t>(y) * ow;
          const int iy = y * g.stride_h - g.pad_h + i;
          __m256 q[kQuarters];
          if (iy >= 0 && iy < g.in_h) {
            const float* src = plane + static_cast<std::size_t>(iy) * g.in_w;
#pragma GCC unroll 4
            for (int k = 0; k + 1 < kQuarters; ++k) q[k] = _mm256_loadu_ps(src + 8 * k);
            q[kQuarters - 1] = _mm256_maskload_ps(src + 8 * (kQuarters - 1), last_quarter);
          } else {
#pragma GCC unroll 4
            for (int k = 0; k < kQuarters; ++k) q[k] = zero;
          }
          for (int j = 0; j < g.kernel_w; ++j) {
#pragma GCC unroll 2
            for (int h = 0; h < kHalves; ++h) {
              __m256 v = zero;
#pragma GCC unroll 4
              for (int k = 0; k < kQuarters; ++k) {
                v = _mm256_blendv_ps(v, _mm256_permutevar8x32_ps(q[k], gather.index[j][h]),
                                     gather.take[j][h][k]);
              }
              float* o = d + j * cols + 8 * h;
              if (at + 8 * h + 8 <= cols) {
                _mm256_storeu_ps(o, v);
              } else {
                store_first(o, v, tail[h]);
              }
            }
          }
        }
      }
    }
  }
}

void im2col_short_rows(const ConvGeometry& g, int batch, const float* input, float* columns) {
  RowGather gather;
  row_gather(g, gather);
  using Fn = void (*)(const ConvGeometry&, const RowGather&, int, const float*, float*);
  constexpr Fn kFixed[4][2] = {{&im2col_short_rows_fixed<1, 1>, &im2col_short_rows_fixed<1, 2>},
                               {&im2col_short_rows_fixed<2, 1>, &im2col_short_rows_fixed<2, 2>},
                               {&im2col_short_rows_fixed<3, 1>, &im2col_short_rows_fixed<3, 2>},
                               {&im2col_short_rows_fixed<4, 1>, &im2col_short_rows_fixed<4, 2>}};
  kFixed[(g.in_w + 7) / 8 - 1][g.out_w() > 8 ? 1 : 0](g, gather, batch, input, columns);
}

// The inverse placement for col2im_pixel_major: lane l of input quarter k (input column
// q = 8k + l) receives tap j = q − (x·stride − pad) of the kernel row read for output column
// x, where 0 ≤ j < kernel_w: lane j mod 8 of that row's half j / 8.
struct RowPlace {
  __m256i index[kShortRowOut][4];    // [x][quarter]: j mod 8 per lane
  __m256 take[kShortRowOut][4][2];   // [x][quarter][half]: lanes receiving a tap of that half
  unsigned halves[kShortRowOut][4];  // bit s: some lane of the quarter receives from half s
};

void row_place(const ConvGeometry& g, RowPlace& r) {
  for (int x = 0; x < g.out_w(); ++x) {
    for (int k = 0; k < 4; ++k) {
      alignas(32) int idx[8] = {};
      alignas(32) int take[2][8] = {};
      unsigned halves = 0;
      for (int l = 0; l < 8; ++l) {
        const int q = 8 * k + l;
        const int j = q - (x * g.stride_w - g.pad_w);
        if (q >= g.in_w || j < 0 || j >= g.kernel_w) continue;
        idx[l] = j % 8;
        take[j / 8][l] = -1;
        halves |= 1u << (j / 8);
      }
      r.index[x][k] = _mm256_load_si256(reinterpret_cast<const __m256i*>(idx));
      for (int h = 0; h < 2; ++h) {
        r.take[x][k][h] =
            _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(take[h])));
      }
      r.halves[x][k] = halves;
    }
  }
}

// Input row iy of kChannels consecutive channels, summed in registers from zero in
// increasing output row, then column, as the scalar loop sums it; lanes a term does not
// reach add +0, which leaves every sum's bits as they are (a sum started at +0 is never −0).
// in_w ≤ 8·kQuarters; kernel rows of ≤ 8·kHalves taps.
template <int kChannels, int kQuarters, int kHalves>
void col2im_rows(const ConvGeometry& g, const RowPlace& place, const float* sample_rows, int c,
                 int iy, float* sample_grad) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t k = g.col_rows();
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  const std::size_t channel_taps = static_cast<std::size_t>(g.kernel_h) * g.kernel_w;
  const __m256i taps[2] = {first_lanes(std::min(g.kernel_w, 8)), first_lanes(g.kernel_w - 8)};
  __m256 acc[kChannels][kQuarters];
#pragma GCC unroll 2
  for (int d = 0; d < kChannels; ++d) {
#pragma GCC unroll 4
    for (int q = 0; q < kQuarters; ++q) acc[d][q] = _mm256_setzero_ps();
  }
  for (int y = 0; y < oh; ++y) {
    const int i = iy + g.pad_h - y * g.stride_h;
    if (i < 0 || i >= g.kernel_h) continue;
    const float* r = sample_rows + static_cast<std::size_t>(y) * ow * k +
                     (static_cast<std::size_t>(c) * g.kernel_h + i) * g.kernel_w;
    for (int x = 0; x < ow; ++x, r += k) {
      __m256 t[kChannels][kHalves];
#pragma GCC unroll 2
      for (int d = 0; d < kChannels; ++d) {
#pragma GCC unroll 2
        for (int h = 0; h < kHalves; ++h) {
          t[d][h] = _mm256_maskload_ps(r + d * channel_taps + 8 * h, taps[h]);
        }
      }
#pragma GCC unroll 4
      for (int q = 0; q < kQuarters; ++q) {
        if (place.halves[x][q] == 0) continue;
#pragma GCC unroll 2
        for (int d = 0; d < kChannels; ++d) {
          __m256 v = _mm256_and_ps(_mm256_permutevar8x32_ps(t[d][0], place.index[x][q]),
                                   place.take[x][q][0]);
          if (kHalves > 1) {
            v = _mm256_or_ps(
                v, _mm256_and_ps(_mm256_permutevar8x32_ps(t[d][kHalves - 1], place.index[x][q]),
                                 place.take[x][q][kHalves - 1]));
          }
          acc[d][q] = _mm256_add_ps(acc[d][q], v);
        }
      }
    }
  }
  // The last quarter's lanes past the row hold zeros; a whole-vector store of them runs into
  // the next rows of the same plane, which are stored after this one, so only a store that
  // would leave the plane stops at the row's end.
  const int last_lanes = g.in_w - 8 * (kQuarters - 1);
  const bool whole_last =
      static_cast<std::size_t>(iy) * g.in_w + 8 * static_cast<std::size_t>(kQuarters) <= in_plane;
#pragma GCC unroll 2
  for (int d = 0; d < kChannels; ++d) {
    float* dst = sample_grad + (c + d) * in_plane + static_cast<std::size_t>(iy) * g.in_w;
#pragma GCC unroll 4
    for (int q = 0; q + 1 < kQuarters; ++q) _mm256_storeu_ps(dst + 8 * q, acc[d][q]);
    if (whole_last) {
      _mm256_storeu_ps(dst + 8 * (kQuarters - 1), acc[d][kQuarters - 1]);
    } else {
      store_first(dst + 8 * (kQuarters - 1), acc[d][kQuarters - 1], last_lanes);
    }
  }
}

template <int kQuarters, int kHalves>
void col2im_pixel_major_fixed(const ConvGeometry& g, const RowPlace& place, int batch,
                              const float* rows, float* input_grad) {
  const int oh = g.out_h(), ow = g.out_w();
  const std::size_t k = g.col_rows();
  const std::size_t in_plane = static_cast<std::size_t>(g.in_h) * g.in_w;
  // Two channels side by side: two independent chains of adds per quarter.
  constexpr int kGroup = 2;
  for (int n = 0; n < batch; ++n) {
    const float* sample_rows = rows + static_cast<std::size_t>(n) * oh * ow * k;
    float* sample_grad = input_grad + static_cast<std::size_t>(n) * g.in_c * in_plane;
    int c = 0;
    for (; c + kGroup <= g.in_c; c += kGroup) {
      for (int iy = 0; iy < g.in_h; ++iy) {
        col2im_rows<kGroup, kQuarters, kHalves>(g, place, sample_rows, c, iy, sample_grad);
      }
    }
    for (; c < g.in_c; ++c) {
      for (int iy = 0; iy < g.in_h; ++iy) {
        col2im_rows<1, kQuarters, kHalves>(g, place, sample_rows, c, iy, sample_grad);
      }
    }
  }
}

void col2im_pixel_major_short_rows(const ConvGeometry& g, int batch, const float* rows,
                                   float* input_grad) {
  RowPlace place;
  row_place(g, place);
  using Fn = void (*)(const ConvGeometry&, const RowPlace&, int, const float*, float*);
  constexpr Fn kFixed[4][2] = {{&col2im_pixel_major_fixed<1, 1>, &col2im_pixel_major_fixed<1, 2>},
                               {&col2im_pixel_major_fixed<2, 1>, &col2im_pixel_major_fixed<2, 2>},
                               {&col2im_pixel_major_fixed<3, 1>, &col2im_pixel_major_fixed<3, 2>},
                               {&col2im_pixel_major_fixed<4, 1>, &col2im_pixel_major_fixed<4, 2>}};
  kFixed[(g.in_w + 7) / 8 - 1][g.kernel_w > 8 ? 1 : 0](g, place, batch, rows, input_grad);
}

#endif  // AVX2

}  // namespace

void im2col(const ConvGeometry& g, int batch, const float* input, float* columns) {
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
  if (short_rows(g)) {
    im2col_short_rows(g, batch, input, columns);
    return;
  }
#endif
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

void col2im(const ConvGeometry& g, int batch, const float* columns, float* input_grad) {
#if defined(__AVX512F__)
  if (short_rows(g)) {
    col2im_short_rows(g, batch, columns, input_grad);
    return;
  }
#endif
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

void col2im_pixel_major_to_pixel_major(const ConvGeometry& g, int batch, const float* rows,
                                       float* input_grad) {
  const int oh = g.out_h(), ow = g.out_w(), c = g.in_c;
  const std::size_t k = g.col_rows();
  const std::size_t sample = static_cast<std::size_t>(g.in_h) * g.in_w * c;
  const std::size_t sample_rows = static_cast<std::size_t>(oh) * ow * k;
  // Taps in decreasing order outside, pixels in increasing order inside: an input element
  // still receives its terms in increasing output row, then column (a larger output row
  // reaches it through a smaller kernel row), and consecutive adds go to different
  // elements (re-reading an element right after storing it waits for the store).
  for (int n = 0; n < batch; ++n) {
    float* dx = input_grad + n * sample;
    const float* sr = rows + n * sample_rows;
    std::fill_n(dx, sample, 0.0f);
    for (int i = g.kernel_h - 1; i >= 0; --i) {
      for (int j = g.kernel_w - 1; j >= 0; --j) {
        const float* tap = sr + static_cast<std::size_t>(i * g.kernel_w + j) * c;
        for (int y = 0; y < oh; ++y) {
          const int iy = y * g.stride_h - g.pad_h + i;
          if (iy < 0 || iy >= g.in_h) continue;
          for (int x = 0; x < ow; ++x) {
            const int ix = x * g.stride_w - g.pad_w + j;
            if (ix < 0 || ix >= g.in_w) continue;
            const float* src = tap + (static_cast<std::size_t>(y) * ow + x) * k;
            float* dst = dx + (static_cast<std::size_t>(iy) * g.in_w + ix) * c;
#if defined(__AVX512F__)
            int q = 0;
            for (; q + 16 <= c; q += 16) {
              _mm512_storeu_ps(dst + q,
                               _mm512_add_ps(_mm512_loadu_ps(dst + q), _mm512_loadu_ps(src + q)));
            }
            if (q < c) {
              const __mmask16 m = lanes(c - q);
              _mm512_mask_storeu_ps(dst + q, m,
                                    _mm512_add_ps(_mm512_maskz_loadu_ps(m, dst + q),
                                                  _mm512_maskz_loadu_ps(m, src + q)));
            }
#else
            for (int q = 0; q < c; ++q) dst[q] += src[q];
#endif
          }
        }
      }
    }
  }
}

void col2im_pixel_major(const ConvGeometry& g, int batch, const float* rows, float* input_grad) {
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
  if (short_rows(g)) {
    col2im_pixel_major_short_rows(g, batch, rows, input_grad);
    return;
  }
#endif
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
