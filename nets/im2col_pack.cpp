#include "nets/im2col_pack.h"

#include <climits>

#include "nets/gemm_kernel.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace alvinn::nets {
namespace {

using detail::kNr;

// Column q of the column matrix (sample n, output pixel (oh, ow)) reads the input at
// base + tap_offset, valid where row iy0 + ti and column ix0 + tj of the tap fall inside
// the image. A column past the matrix edge gets iy0 = INT_MIN / 2 (never valid).
struct Column {
  int base;
  int iy0;
  int ix0;
};

// Tap t (row of the column matrix) = channel c, kernel row ti, kernel column tj.
struct Tap {
  int offset;  // c·H·W + ti·W + tj
  int ti;
  int tj;
};

// Walks consecutive columns q = (n·out_h + oh)·out_w + ow without divisions per step.
class ColumnWalker {
 public:
  ColumnWalker(const ConvGeometry& g, int q) : g_(g), ow_n_(g.out_w()), oh_n_(g.out_h()) {
    const int pixels = ow_n_ * oh_n_;
    n_ = q / pixels;
    const int p = q % pixels;
    oh_ = p / ow_n_;
    ow_ = p % ow_n_;
  }
  Column get() const {
    const int iy0 = oh_ * g_.stride_h - g_.pad_h;
    const int ix0 = ow_ * g_.stride_w - g_.pad_w;
    return {(n_ * g_.in_c * g_.in_h + iy0) * g_.in_w + ix0, iy0, ix0};
  }
  void next() {
    if (++ow_ == ow_n_) {
      ow_ = 0;
      if (++oh_ == oh_n_) {
        oh_ = 0;
        ++n_;
      }
    }
  }

 private:
  const ConvGeometry& g_;
  int ow_n_, oh_n_;
  int n_ = 0, oh_ = 0, ow_ = 0;
};

// Walks consecutive taps t = (c·kernel_h + ti)·kernel_w + tj.
class TapWalker {
 public:
  TapWalker(const ConvGeometry& g, int t) : g_(g) {
    const int taps = g.kernel_h * g.kernel_w;
    c_ = t / taps;
    ti_ = t % taps / g.kernel_w;
    tj_ = t % g.kernel_w;
  }
  Tap get() const { return {(c_ * g_.in_h + ti_) * g_.in_w + tj_, ti_, tj_}; }
  void next() {
    if (++tj_ == g_.kernel_w) {
      tj_ = 0;
      if (++ti_ == g_.kernel_h) {
        ti_ = 0;
        ++c_;
      }
    }
  }

 private:
  const ConvGeometry& g_;
  int c_ = 0, ti_ = 0, tj_ = 0;
};

constexpr int kNever = INT_MIN / 2;

[[maybe_unused]] inline float read(const ConvGeometry& g, const float* in, const Column& col,
                                   const Tap& tap) {
  const int iy = col.iy0 + tap.ti;
  const int ix = col.ix0 + tap.tj;
  if (iy < 0 || iy >= g.in_h || ix < 0 || ix >= g.in_w) return 0.0f;
  return in[col.base + tap.offset];
}

// Forward panel: rows = taps [p0, p0+kc), lanes = columns [j0, j0+nr).
void pack_columns(const void* ctx, int p0, int kc, int j0, int nr, float* bp) {
  const auto& src = *static_cast<const Im2colInput*>(ctx);
  const ConvGeometry& g = *src.geometry;
  alignas(64) int base[kNr], iy0[kNr], ix0[kNr];
  ColumnWalker walk(g, j0);
  for (int j = 0; j < kNr; ++j) {
    Column col{0, kNever, 0};
    if (j < nr) {
      col = walk.get();
      walk.next();
    }
    base[j] = col.base;
    iy0[j] = col.iy0;
    ix0[j] = col.ix0;
  }
  TapWalker taps(g, p0);
#if defined(__AVX512F__)
  const __m512i h = _mm512_set1_epi32(g.in_h);
  const __m512i w = _mm512_set1_epi32(g.in_w);
  __m512i vb[kNr / 16], vy[kNr / 16], vx[kNr / 16];
  for (int v = 0; v < kNr / 16; ++v) {
    vb[v] = _mm512_load_si512(base + 16 * v);
    vy[v] = _mm512_load_si512(iy0 + 16 * v);
    vx[v] = _mm512_load_si512(ix0 + 16 * v);
  }
  for (int kk = 0; kk < kc; ++kk, taps.next(), bp += kNr) {
    const Tap tap = taps.get();
    const __m512i ti = _mm512_set1_epi32(tap.ti);
    const __m512i tj = _mm512_set1_epi32(tap.tj);
    const __m512i off = _mm512_set1_epi32(tap.offset);
    for (int v = 0; v < kNr / 16; ++v) {
      // Unsigned compares: a negative row or column wraps to a huge value and fails.
      const __mmask16 ok = _mm512_cmplt_epu32_mask(_mm512_add_epi32(vy[v], ti), h) &
                           _mm512_cmplt_epu32_mask(_mm512_add_epi32(vx[v], tj), w);
      const __m512 x = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), ok,
                                                _mm512_add_epi32(vb[v], off), src.input, 4);
      _mm512_store_ps(bp + 16 * v, x);
    }
  }
#else
  for (int kk = 0; kk < kc; ++kk, taps.next(), bp += kNr) {
    const Tap tap = taps.get();
    for (int j = 0; j < kNr; ++j) bp[j] = read(g, src.input, {base[j], iy0[j], ix0[j]}, tap);
  }
#endif
}

}  // namespace

PanelSource im2col_panels(const Im2colInput& in) { return {&pack_columns, &in}; }

}  // namespace alvinn::nets
