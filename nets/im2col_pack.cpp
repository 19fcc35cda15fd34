#include "nets/im2col_pack.h"

#include "common/error.h"
#include "nets/backend.h"
#include "nets/compute.h"
#include "nets/im2col_walk.h"

namespace alvinn::nets {
namespace {

// Panels are at most this wide (the AVX-512 tile's 32 columns).
constexpr int kMaxWidth = 32;

// The scalar packers: any geometry, any build; the definitions the vector ones equal.
// Forward panel: rows = taps [p0, p0+kc), lanes = columns [j0, j0+nr).
void pack_columns_scalar(const void* ctx, int p0, int kc, int j0, int nr, int width, float* bp) {
  const Im2colInput& src = *static_cast<const Im2colInput*>(ctx);
  const ConvGeometry& g = *src.geometry;
  ALVINN_CHECK(width <= kMaxWidth);
  Column cols[kMaxWidth];
  ColumnWalker walk(g, j0);
  for (int j = 0; j < width; ++j) {
    cols[j] = Column{0, kNever, 0};
    if (j < nr) {
      cols[j] = walk.get();
      walk.next();
    }
  }
  TapWalker taps(g, p0);
  for (int kk = 0; kk < kc; ++kk, taps.next(), bp += width) {
    const Tap tap = taps.get();
    for (int j = 0; j < width; ++j) bp[j] = read(g, src.input, cols[j], tap);
  }
}

// Transposed panel: rows = columns (output pixels) [p0, p0+kc), lanes = taps [j0, j0+nr).
void pack_pixels_scalar(const void* ctx, int p0, int kc, int j0, int nr, int width, float* bp) {
  const Im2colInput& src = *static_cast<const Im2colInput*>(ctx);
  const ConvGeometry& g = *src.geometry;
  ALVINN_CHECK(width <= kMaxWidth);
  Tap taps[kMaxWidth];
  TapWalker walk_taps(g, j0);
  for (int j = 0; j < nr; ++j, walk_taps.next()) taps[j] = walk_taps.get();
  ColumnWalker walk(g, p0);
  for (int kk = 0; kk < kc; ++kk, walk.next(), bp += width) {
    const Column col = walk.get();
    for (int j = 0; j < width; ++j) bp[j] = j < nr ? read(g, src.input, col, taps[j]) : 0.0f;
  }
}

}  // namespace

PanelSource im2col_panels(const Compute& cx, const Im2colInput& in) {
  const detail::Backend& be = cx.backend();
  detail::PanelPack pack = nullptr;
  if (be.forward_panel_packer != nullptr) pack = be.forward_panel_packer(*in.geometry);
  return {pack != nullptr ? pack : &pack_columns_scalar, &in};
}

PanelSource im2col_panels_transposed(const Compute& cx, const Im2colInput& in) {
  const detail::Backend& be = cx.backend();
  detail::PanelPack pack = nullptr;
  if (be.transposed_panel_packer != nullptr) pack = be.transposed_panel_packer(*in.geometry);
  return {pack != nullptr ? pack : &pack_pixels_scalar, &in};
}

bool implicit_im2col_is_fast(const Compute& cx, const ConvGeometry& g) {
  const detail::Backend& be = cx.backend();
  return be.implicit_im2col_is_fast != nullptr && be.implicit_im2col_is_fast(g);
}

}  // namespace alvinn::nets
