#pragma once
// Implicit im2col: the column matrix of nets/im2col.h is never written out; the GEMM core
// asks for it one packed B panel at a time (nets::PanelSource in nets/gemm.h) and these
// routines build those panels straight from the NCHW input. That saves the full write and
// re-read of the K × N·P column matrix (conv2 of the driving CNN at batch 64: 3.8 MB, which
// lives in L3), for the forward product and for the weight gradient alike.

#include "nets/gemm.h"
#include "nets/im2col.h"

namespace alvinn::nets {

// What the panel packers read: geometry, batch size and the batch's NCHW input (borrowed).
struct Im2colInput {
  const ConvGeometry* geometry = nullptr;
  int batch = 0;
  const float* input = nullptr;
};

// op(B) = the column matrix (K × N·P), for out = W · columns (the forward), packed by cx's
// backend (for a GEMM on that backend). ctx points at the Im2colInput, which must outlive
// the GEMM call.
PanelSource im2col_panels(const Compute& cx, const Im2colInput& in);

// op(B) = the column matrix transposed (N·P × K), for dW = dY · columnsᵀ (the weight
// gradient): panel rows are output pixels, lanes are taps. Same rules as im2col_panels.
PanelSource im2col_panels_transposed(const Compute& cx, const Im2colInput& in);

// True when cx's backend packs both panel kinds with vector code for geometry g (AVX-512:
// input rows ≤ 32 floats, kernel rows ≥ 2 taps): then they cost less than writing the
// column matrix and packing it. Otherwise they are correct but slow (scalar loops).
bool implicit_im2col_is_fast(const Compute& cx, const ConvGeometry& g);

}  // namespace alvinn::nets
