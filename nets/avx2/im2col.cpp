// The AVX2 im2col and pixel-major col2im paths for short rows (nets/short_rows.h): same values
// and summation orders as the portable loops of nets/im2col.cpp (the contracts are in
// nets/im2col.h).

#include "nets/avx2/kernels.h"
#include "nets/avx2/simd.h"
#include "nets/backend_util.h"
#include "nets/short_rows.h"

namespace alvinn::nets::avx2 {
namespace {

// AVX2 short rows (the same geometries as above): an input row of ≤ 32 floats is four ymm
// quarters of 8, an output row of ≤ 16 two halves. Output lane x of kernel column j reads
// input float q = x·stride − pad + j, lane q mod 8 of quarter q / 8: one permute per quarter
// a half reads from, blended in where valid (padding stays zero).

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
  const int tail[2] = {imin(ow, 8), ow - 8};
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
  const __m256i taps[2] = {first_lanes(imin(g.kernel_w, 8)), first_lanes(g.kernel_w - 8)};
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

}  // namespace

bool im2col(const ConvGeometry& g, int batch, const float* input, float* columns) {
  if (!short_rows(g)) return false;
  im2col_short_rows(g, batch, input, columns);
  return true;
}

bool col2im_pixel_major(const ConvGeometry& g, int batch, const float* rows, float* input_grad) {
  if (!short_rows(g)) return false;
  col2im_pixel_major_short_rows(g, batch, rows, input_grad);
  return true;
}

}  // namespace alvinn::nets::avx2
