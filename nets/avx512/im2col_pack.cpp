// The AVX-512 implicit im2col packers (nets/im2col_pack.h): forward panels from permutes of
// whole input rows of ≤ 32 floats, transposed panels from masked loads of runs of taps. Each
// panel equals the portable packers' (nets/im2col_pack.cpp) float for float.

#include "nets/im2col_pack.h"

#include <cstdint>
#include <utility>

#include "nets/avx512/kernels.h"
#include "nets/avx512/simd.h"
#include "nets/backend_util.h"
#include "nets/im2col_walk.h"

namespace alvinn::nets::avx512 {
namespace {

// The forward's vector path holds one input row in two zmm registers.
constexpr int kVectorRow = 32;

// input + index as a pointer for masked loads whose first lanes may lie before the array
// (those lanes are masked off and never read): integer arithmetic, not pointer arithmetic.
inline const float* masked_base(const float* input, std::ptrdiff_t index) {
  return reinterpret_cast<const float*>(reinterpret_cast<std::uintptr_t>(input) +
                                        static_cast<std::uintptr_t>(index * 4));
}

// Runs come in lane order; the index of the first one in the panel's high half (16–31).
template <class Run>
int high_half_start(const Run* runs, int count) {
  int split = 0;
  while (split < count && runs[split].half == 0) ++split;
  return split;
}

// Forward panel lanes [lane, lane + len) in one half (16 lanes) of the panel that are
// consecutive output columns of one output row: for every tap they read one input row,
// and their input columns for kernel column tj are column0 + tj.
struct PixelRun {
  __m512i column0;  // per lane: x·stride_w − pad_w (lanes outside the run: don't care)
  __mmask16 mask;   // the run's lanes within its half
  int half;
  int base;  // input index of (sample, channel 0, row iy0, column 0)
  int iy0;   // y·stride_h − pad_h
};

int pixel_runs(const ConvGeometry& g, int j0, int nr, PixelRun* runs) {
  const int ow = g.out_w();
  ColumnWalker walk(g, j0);
  int n = walk.n(), y = walk.oh(), x = walk.ow();
  int count = 0;
  for (int lane = 0; lane < nr;) {
    const int half = lane / 16;
    const int l0 = lane % 16;
    const int len = imin(imin(ow - x, nr - lane), 16 - l0);
    alignas(64) int column[16];
    for (int l = 0; l < 16; ++l) column[l] = (x + l - l0) * g.stride_w - g.pad_w;
    PixelRun& r = runs[count++];
    r.column0 = _mm512_load_si512(column);
    r.mask = static_cast<__mmask16>(lanes(len) << l0);
    r.half = half;
    r.iy0 = y * g.stride_h - g.pad_h;
    r.base = (n * g.in_c * g.in_h + r.iy0) * g.in_w;
    lane += len;
    x += len;
    if (x == ow) {
      x = 0;
      if (++y == g.out_h()) {
        y = 0;
        ++n;
      }
    }
  }
  return count;
}

// Forward panel from permutes of whole input rows (in_w ≤ 32): per tap and run, the row is
// two loads, and the run's lanes are one two-source permute by column0 + tj (the stride-s
// reads of im2col_short_rows, placed at the run's lanes). Padded taps are masked to zero.
template <bool kPadded>
void pack_columns_vector(const Im2colInput& src, int p0, int kc, int j0, int nr, float* bp) {
  const ConvGeometry& g = *src.geometry;
  PixelRun runs[kNr];
  const int count = pixel_runs(g, j0, nr, runs);
  const int split = high_half_start(runs, count);
  const __mmask16 load_lo = lanes(g.in_w), load_hi = lanes(g.in_w - 16);
  const bool two_halves = g.in_w > 16;
  const __m512i width = _mm512_set1_epi32(g.in_w);
  TapWalker taps(g, p0);
  for (int kk = 0; kk < kc; ++kk, taps.next(), bp += kNr) {
    const Tap tap = taps.get();
    const __m512i tj = _mm512_set1_epi32(tap.tj);
    const int row_offset = tap.offset - tap.tj;  // (c·H + ti)·W
    // Runs come in lane order: [0, split) fill the low half, [split, count) the high one
    // (two loops, so each half stays in a register).
    const auto fill = [&](int r_begin, int r_end) {
      __m512 v = _mm512_setzero_ps();
      for (int r = r_begin; r < r_end; ++r) {
        const PixelRun& run = runs[r];
        if (kPadded && static_cast<unsigned>(run.iy0 + tap.ti) >= static_cast<unsigned>(g.in_h)) {
          continue;
        }
        // One index first: run.base alone is negative for a top-padded row of sample 0.
        const float* row = src.input + (run.base + row_offset);
        const __m512 lo = _mm512_maskz_loadu_ps(load_lo, row);
        const __m512 hi = two_halves ? _mm512_maskz_loadu_ps(load_hi, row + 16) : lo;
        const __m512i index = _mm512_add_epi32(run.column0, tj);
        __mmask16 valid = run.mask;
        if (kPadded) valid &= _mm512_cmplt_epu32_mask(index, width);
        v = _mm512_mask_mov_ps(v, valid, _mm512_permutex2var_ps(lo, index, hi));
      }
      return v;
    };
    _mm512_store_ps(bp, fill(0, split));
    _mm512_store_ps(bp + 16, fill(split, count));
  }
}

// Calls f(std::integral_constant<int, count>{}) for 1 ≤ count ≤ kMaxHalfRuns: the unrolled
// per-half packers below are instantiated for each run count.
constexpr int kMaxHalfRuns = 8;
template <class F, int... kCounts>
void with_run_count(int count, F&& f, std::integer_sequence<int, kCounts...>) {
  ALVINN_BACKEND_CHECK(count >= 1 && count <= kMaxHalfRuns);
  (void)((count == kCounts + 1 ? (f(std::integral_constant<int, kCounts + 1>{}), true) : false) ||
         ...);
}
template <class F>
void with_run_count(int count, F&& f) {
  with_run_count(count, f, std::make_integer_sequence<int, kMaxHalfRuns>{});
}

// Packs a panel half by half: runs [0, count) come in lane order, those of the low half
// first; for each half, pack_half(run count as a constant, first run, dst) writes its 16
// lanes of every row, and a half without runs is zeroed. Returns false (and writes nothing)
// when a half has more than kMaxHalfRuns runs: the caller's general loop takes the panel.
template <class Run, class PackHalf>
bool pack_by_halves(const Run* runs, int count, int kc, float* bp, PackHalf&& pack_half) {
  const int split = high_half_start(runs, count);
  if (split > kMaxHalfRuns || count - split > kMaxHalfRuns) return false;
  for (int h = 0; h < 2; ++h) {
    const int first = h == 0 ? 0 : split;
    const int n = h == 0 ? split : count - split;
    float* dst = bp + 16 * h;
    if (n == 0) {
      for (int kk = 0; kk < kc; ++kk) _mm512_store_ps(dst + kk * kNr, _mm512_setzero_ps());
      continue;
    }
    with_run_count(n, [&](auto k) { pack_half(k, first, dst); });
  }
  return true;
}

// One half of every row of an unpadded forward panel made of exactly kRuns runs: with the
// count known the loop over runs unrolls, and each run's input columns, mask and row base
// stay in registers across all taps.
template <int kRuns>
void pack_columns_half(const Im2colInput& src, const PixelRun* runs, int p0, int kc, float* dst) {
  const ConvGeometry& g = *src.geometry;
  __m512i column0[kRuns];
  __mmask16 mask[kRuns];
  const float* base[kRuns];
  for (int r = 0; r < kRuns; ++r) {
    column0[r] = runs[r].column0;
    mask[r] = runs[r].mask;
    base[r] = src.input + runs[r].base;
  }
  const __mmask16 load_lo = lanes(g.in_w), load_hi = lanes(g.in_w - 16);
  const bool two_halves = g.in_w > 16;
  TapWalker taps(g, p0);
  for (int kk = 0; kk < kc; ++kk, taps.next(), dst += kNr) {
    const Tap tap = taps.get();
    const __m512i tj = _mm512_set1_epi32(tap.tj);
    const int row_offset = tap.offset - tap.tj;  // (c·H + ti)·W
    __m512 v = _mm512_setzero_ps();
#pragma GCC unroll 8
    for (int r = 0; r < kRuns; ++r) {
      const float* row = base[r] + row_offset;
      const __m512 lo = _mm512_maskz_loadu_ps(load_lo, row);
      const __m512 hi = two_halves ? _mm512_maskz_loadu_ps(load_hi, row + 16) : lo;
      v = _mm512_mask_mov_ps(v, mask[r],
                             _mm512_permutex2var_ps(lo, _mm512_add_epi32(column0[r], tj), hi));
    }
    _mm512_store_ps(dst, v);
  }
}

// Unpadded forward panel, half by half through pack_columns_half; halves of more than
// eight runs (output rows of 1–2 pixels) take the general loop.
void pack_columns_unpadded(const Im2colInput& src, int p0, int kc, int j0, int nr, float* bp) {
  PixelRun runs[kNr];
  const int count = pixel_runs(*src.geometry, j0, nr, runs);
  const bool done = pack_by_halves(runs, count, kc, bp, [&](auto k, int first, float* dst) {
    pack_columns_half<decltype(k)::value>(src, runs + first, p0, kc, dst);
  });
  if (!done) pack_columns_vector<false>(src, p0, kc, j0, nr, bp);
}

// Transposed panel lanes [lane, lane + len) in one half that are consecutive kernel columns
// of one kernel row of one channel: for every pixel they are len consecutive input floats.
struct TapRun {
  int half;
  int lane;  // first lane within the half
  int len;
  int offset;  // (c·H + ti)·W + tj of the first tap
  int ti;
  int tj;
};

int tap_runs(const ConvGeometry& g, int j0, int nr, TapRun* runs) {
  TapWalker walk(g, j0);
  int count = 0;
  for (int lane = 0; lane < nr; ++lane, walk.next()) {
    const Tap t = walk.get();
    if (count > 0 && lane % 16 != 0) {
      TapRun& last = runs[count - 1];
      if (t.ti == last.ti && t.tj == last.tj + last.len && t.offset == last.offset + last.len) {
        ++last.len;
        continue;
      }
    }
    runs[count++] = TapRun{lane / 16, lane % 16, 1, t.offset, t.ti, t.tj};
  }
  return count;
}

// Transposed panel from masked loads: per pixel and run, one load of len consecutive input
// floats into the run's lanes (a 5×5 kernel: 7–8 loads per 32 taps instead of a 16 × 16
// transpose of a column matrix read from L3). Padding clips each run's lanes.
template <bool kPadded>
void pack_pixels_vector(const Im2colInput& src, int p0, int kc, int j0, int nr, float* bp) {
  const ConvGeometry& g = *src.geometry;
  TapRun runs[kNr];
  const int count = tap_runs(g, j0, nr, runs);
  __mmask16 masks[kNr];
  for (int r = 0; r < count; ++r)
    masks[r] = static_cast<__mmask16>(lanes(runs[r].len) << runs[r].lane);
  const int split = high_half_start(runs, count);
  ColumnWalker walk(g, p0);
  for (int kk = 0; kk < kc; ++kk, walk.next(), bp += kNr) {
    const Column col = walk.get();
    // Runs come in lane order: [0, split) fill the low half, [split, count) the high one.
    const auto fill = [&](int r_begin, int r_end) {
      __m512 v = _mm512_setzero_ps();
      for (int r = r_begin; r < r_end; ++r) {
        const TapRun& run = runs[r];
        __mmask16 mask = masks[r];
        if (kPadded) {
          if (static_cast<unsigned>(col.iy0 + run.ti) >= static_cast<unsigned>(g.in_h)) continue;
          const int ix = col.ix0 + run.tj;  // input column of the run's first lane
          const int first = imax(0, -ix);
          const int end = imin(run.len, g.in_w - ix);
          if (end <= first) continue;
          mask = static_cast<__mmask16>(lanes(end - first) << (run.lane + first));
        }
        // Zero-masked loads ORed together: no chain of merges through v.
        v = _mm512_or_ps(
            v, _mm512_maskz_loadu_ps(
                   mask, masked_base(src.input, std::ptrdiff_t{col.base} + run.offset - run.lane)));
      }
      return v;
    };
    _mm512_store_ps(bp, fill(0, split));
    _mm512_store_ps(bp + 16, fill(split, count));
  }
}

// One half (16 lanes) of every row of an unpadded transposed panel, for a half made of
// exactly kRuns runs: with the count known, the loop over runs unrolls and each run's mask
// and offset stay in registers across all pixels (per run: one load and one OR).
template <int kRuns>
void pack_pixels_half(const Im2colInput& src, const TapRun* runs, const __mmask16* masks, int p0,
                      int kc, float* dst) {
  std::ptrdiff_t offset[kRuns];
  __mmask16 mask[kRuns];
  for (int r = 0; r < kRuns; ++r) {
    offset[r] = std::ptrdiff_t{runs[r].offset} - runs[r].lane;
    mask[r] = masks[r];
  }
  ColumnWalker walk(*src.geometry, p0);
  for (int kk = 0; kk < kc; ++kk, walk.next(), dst += kNr) {
    const std::ptrdiff_t base = walk.get().base;
    __m512 v = _mm512_setzero_ps();
#pragma GCC unroll 8
    for (int r = 0; r < kRuns; ++r) {
      v = _mm512_or_ps(v, _mm512_maskz_loadu_ps(mask[r], masked_base(src.input, base + offset[r])));
    }
    _mm512_store_ps(dst, v);
  }
}

// Unpadded transposed panel, half by half through pack_pixels_half; halves of more than
// eight runs (kernels 1–2 taps wide) take the general loop.
void pack_pixels_unpadded(const Im2colInput& src, int p0, int kc, int j0, int nr, float* bp) {
  TapRun runs[kNr];
  const int count = tap_runs(*src.geometry, j0, nr, runs);
  __mmask16 masks[kNr];
  for (int r = 0; r < count; ++r) {
    masks[r] = static_cast<__mmask16>(lanes(runs[r].len) << runs[r].lane);
  }
  const bool done = pack_by_halves(runs, count, kc, bp, [&](auto k, int first, float* dst) {
    pack_pixels_half<decltype(k)::value>(src, runs + first, masks + first, p0, kc, dst);
  });
  if (!done) pack_pixels_vector<false>(src, p0, kc, j0, nr, bp);
}

bool padded(const ConvGeometry& g) { return g.pad_h != 0 || g.pad_w != 0; }

// PanelSource::pack forms (ctx: the Im2colInput); width is always kNr here.
void columns_padded_panel(const void* ctx, int p0, int kc, int j0, int nr, int /*width*/,
                          float* bp) {
  pack_columns_vector<true>(*static_cast<const Im2colInput*>(ctx), p0, kc, j0, nr, bp);
}
void columns_unpadded_panel(const void* ctx, int p0, int kc, int j0, int nr, int /*width*/,
                            float* bp) {
  pack_columns_unpadded(*static_cast<const Im2colInput*>(ctx), p0, kc, j0, nr, bp);
}
void pixels_padded_panel(const void* ctx, int p0, int kc, int j0, int nr, int /*width*/,
                         float* bp) {
  pack_pixels_vector<true>(*static_cast<const Im2colInput*>(ctx), p0, kc, j0, nr, bp);
}
void pixels_unpadded_panel(const void* ctx, int p0, int kc, int j0, int nr, int /*width*/,
                           float* bp) {
  pack_pixels_unpadded(*static_cast<const Im2colInput*>(ctx), p0, kc, j0, nr, bp);
}

}  // namespace

detail::PanelPack forward_panel_packer(const ConvGeometry& g) {
  if (g.in_w > kVectorRow) return nullptr;
  return padded(g) ? &columns_padded_panel : &columns_unpadded_panel;
}

detail::PanelPack transposed_panel_packer(const ConvGeometry& g) {
  return padded(g) ? &pixels_padded_panel : &pixels_unpadded_panel;
}

bool implicit_im2col_is_fast(const ConvGeometry& g) {
  return g.in_w <= kVectorRow && g.kernel_w >= 2;
}

}  // namespace alvinn::nets::avx512
