#pragma once
// Implicit im2col: the column matrix of nets/im2col.h is never written out; the GEMM core
// asks for it one packed B panel at a time (nets::PanelSource in nets/gemm.h) and these
// routine gathers those panels straight from the NCHW input. That saves the full write and
// re-read of the K × N·P column matrix (conv2 of the driving CNN at batch 64: 3.8 MB).

#include "nets/gemm.h"
#include "nets/im2col.h"

namespace alvinn::nets {

// What the panel packers read: geometry, batch size and the batch's NCHW input (borrowed).
struct Im2colInput {
  const ConvGeometry* geometry = nullptr;
  int batch = 0;
  const float* input = nullptr;
};

// op(B) = the column matrix (K × N·P), for out = W · columns (the forward). ctx points at
// the Im2colInput, which must outlive the GEMM call.
PanelSource im2col_panels(const Im2colInput& in);

}  // namespace alvinn::nets
