#pragma once
// Internal to the implicit im2col packers (the portable ones in nets/im2col_pack.cpp and the
// AVX-512 ones): how a column (output pixel) and a tap (row) of the column matrix of
// nets/im2col.h map onto the NCHW input, walked without a division per step. Internal
// linkage: each source gets its own copy.

#include <climits>

#include "nets/im2col.h"

namespace alvinn::nets {
namespace {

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
  // Output row and column of the current column (sample n is in get().base).
  int oh() const { return oh_; }
  int ow() const { return ow_; }
  int n() const { return n_; }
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

inline float read(const ConvGeometry& g, const float* in, const Column& col, const Tap& tap) {
  const int iy = col.iy0 + tap.ti;
  const int ix = col.ix0 + tap.tj;
  if (iy < 0 || iy >= g.in_h || ix < 0 || ix >= g.in_w) return 0.0f;
  return in[col.base + tap.offset];
}

// The scalar packers: any geometry, any build; the definitions the vector ones equal.

}  // namespace
}  // namespace alvinn::nets
