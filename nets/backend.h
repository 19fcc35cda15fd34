#pragma once
// Internal to nets/: the kernel table of one backend (nets/isa.h), filled by its sources —
// nets/avx512/ and nets/avx2/ (each compiled with its own instruction-set flags, see
// nets/CMakeLists.txt) and nets/eigen/ (generic flags). The generic drivers (nets/gemm.cpp,
// im2col.cpp, im2col_pack.cpp, transpose.cpp, conv_direct.cpp, conv2d.cpp) call through the
// table once per tile, panel, row or image, never per element. A null entry means "the
// backend has nothing special here": the driver's portable code runs; entries returning bool
// return false (having done nothing) for shapes they have no path for.
//
// Rule for backend sources (the reason this header holds declarations only): a function
// compiled with -mavx512f must never be one that generic code can end up calling. Inline
// functions and templates (std::min, std::fill, inline members of nets types, structs with
// default member initialisers constructed there) are emitted in every translation unit that
// uses them without inlining, and the linker keeps any one copy — possibly the AVX-512 one,
// which then dies with SIGILL on an AVX2 machine. So backend sources use only intrinsics,
// their own helpers in anonymous namespaces, the plain structs below, ConvGeometry's fields
// and always-inline accessors, and out-of-line nets functions (gemm_k_block, Compute's
// members). tools/check-isa-leaks.sh checks the linked binary.

#include <cstddef>

#include "nets/im2col.h"
#include "nets/isa.h"

namespace alvinn::nets {

class Compute;

namespace detail {

// How a micro-kernel writes its tile T (= op(A)·op(B) over one k block) into C:
// C = alpha·T + beta·C, then (only if this is the last k block) + row_bias[r] + col_bias[j]
// and max(·, 0) if relu. beta == 0 never reads C. Bias pointers are already offset to the
// tile's first row / column; null means no bias. Always initialised in full (no defaults:
// see the rule above).
struct TileStore {
  float alpha;
  float beta;
  const float* row_bias;  // [rows of C] or null
  const float* col_bias;  // [columns of C] or null
  bool relu;
};

// A product with stored operands, C[m×n] = store(op(A)·op(B)): op(A)[i][p] is a[i·lda + p]
// (ta: a[p·lda + i]), op(B)[p][j] is b[p·ldb + j] (tb: b[j·ldb + p]). `whole` is the store
// of the whole product (bias pointers for all of C, not offset).
struct StoredProduct {
  bool ta;
  bool tb;
  int m;
  int n;
  int k;
  const float* a;
  std::ptrdiff_t lda;
  const float* b;
  std::ptrdiff_t ldb;
  float* c;
  std::ptrdiff_t ldc;
  TileStore whole;
};

// PanelSource::pack (nets/gemm.h): rows [p0, p0+kc) × columns [j0, j0+nr) of an implicit
// op(B) into bp, kc rows of width floats, zeros past nr.
using PanelPack = void (*)(const void* ctx, int p0, int kc, int j0, int nr, int width, float* bp);

struct Backend {
  const char* name;  // isa_name of its Isa

  // ---- GEMM (nets/gemm.cpp). Packed layouts (BLIS style, row-major C):
  // - A panel: mr rows of op(A) × kc columns, k-major: ap[kk·mr + r], rows past the matrix
  //   edge zero, so the kernel always computes a full mr × nr tile;
  // - B panel: kc rows of op(B) × nr columns, k-major: bp[kk·nr + j], zero-padded likewise.
  // The kernel's k loop runs kk = 0, 1, ..., kc-1 in order, so every element of C is summed
  // in one fixed order whatever the thread count.
  int mr;  // tile rows (0: no packed path, `product` does every stored product)
  int nr;  // tile columns = width of B panels (also of implicit panels without a packed path)
  // C[0:mr', 0:nr'] (row stride ldc) ← store(Ap·Bp) over kc; 1 ≤ mr' ≤ mr, 1 ≤ nr' ≤ nr.
  // ap and bp are packed panels, 64-byte aligned.
  void (*micro_kernel)(int kc, const float* ap, const float* bp, float* c, std::ptrdiff_t ldc,
                       int mr, int nr, const TileStore& store);
  // The same tile with op(A) = A read in place (row r at a + r·lda): for products that use
  // each A panel with only one or two B panels. Same results as micro_kernel. Optional.
  void (*micro_kernel_in_place_a)(int kc, const float* a, std::ptrdiff_t lda, const float* bp,
                                  float* c, std::ptrdiff_t ldc, int mr, int nr,
                                  const TileStore& store);
  // Rows [i0, i0+mr') × columns [p0, p0+kc) of op(A) into one A panel (trans: A stored k × m).
  void (*pack_a)(bool trans, const float* a, std::ptrdiff_t lda, int i0, int mr, int p0, int kc,
                 float* ap);
  // Rows [p0, p0+kc) × columns [j0, j0+nr') of op(B) into one B panel (trans: B stored n × k).
  void (*pack_b)(bool trans, const float* b, std::ptrdiff_t ldb, int p0, int kc, int j0, int nr,
                 float* bp);
  // Kernels that read thin products in place (no packing): compute columns [j_begin, j_end)
  // of C and return true when p's shape is one of theirs. The choice depends on the shape
  // alone (never on the columns), so every thread count sums each element the same way.
  // Optional.
  bool (*direct_columns)(const StoredProduct& p, int j_begin, int j_end);
  // Every stored product, columns [j_begin, j_end) of C (a backend without a packed path).
  void (*product)(const StoredProduct& p, int j_begin, int j_end);
  // True when every stored product sums each element as the packed path would (one FMA chain
  // from zero per k block, the same store), i.e. direct_columns, where it applies, gives the
  // packed path's bits. Conv2d relies on it to mix direct and GEMM paths (nets/conv2d.cpp).
  bool stored_products_have_packed_bits;

  // ---- im2col / col2im (nets/im2col.h has the contracts): vector paths for the geometries
  // they take (false otherwise).
  bool (*im2col)(const ConvGeometry& g, int batch, const float* input, float* columns);
  bool (*col2im)(const ConvGeometry& g, int batch, const float* columns, float* input_grad);
  bool (*col2im_pixel_major)(const ConvGeometry& g, int batch, const float* rows,
                             float* input_grad);
  bool (*col2im_pixel_major_to_pixel_major)(const ConvGeometry& g, int batch, const float* rows,
                                            float* input_grad);

  // ---- implicit im2col panels (nets/im2col_pack.h): the backend's packers of forward and
  // transposed panels for g (ctx: an Im2colInput; panels nr wide), or null where it has none
  // (the portable packers run).
  PanelPack (*forward_panel_packer)(const ConvGeometry& g);
  PanelPack (*transposed_panel_packer)(const ConvGeometry& g);
  // True when both packers have vector paths for g, so that implicit panels cost less than
  // writing the column matrix and packing it. Optional (absent: never).
  bool (*implicit_im2col_is_fast)(const ConvGeometry& g);

  // ---- nets::transpose (nets/transpose.h). Optional.
  void (*transpose)(const float* src, std::ptrdiff_t lds, int rows, int cols, float* dst,
                    std::ptrdiff_t ldd, const float* keep);

  // ---- direct convolutions (nets/conv_direct.h has the contracts). Optional, in pairs:
  // supported is null when the backend has no such kernel.
  bool (*direct_forward_supported)(const ConvGeometry& g);
  std::size_t (*direct_forward_scratch)(const ConvGeometry& g);
  void (*direct_forward)(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                         bool input_pixel_major, const float* weights, const float* bias, bool relu,
                         float* rows, float* y, float* scratch);
  bool (*direct_weight_grad_supported)(const ConvGeometry& g, bool input_pixel_major);
  std::size_t (*direct_weight_grad_scratch)(const ConvGeometry& g, int batch,
                                            bool input_pixel_major);
  void (*direct_weight_grad)(const Compute& cx, const ConvGeometry& g, int batch,
                             const float* input, bool input_pixel_major, const float* dy_pm,
                             float* dw, float* scratch);

  // ---- Conv2d's own passes over its gradients (nets/conv2d.cpp has the portable forms).
  // Row o of a channel-major gradient: dst[s·pixels + p] = dy[s·stride + p]·[y > 0 if y], for
  // `samples` samples; returns the row's sum in the backend's fixed order. Optional.
  float (*gather_grad_row)(const float* dy, const float* y, std::ptrdiff_t stride, int samples,
                           int pixels, float* dst);
  // db[o] = Σ rows[q·width + o] over batch·pixels rows, summed as gather_grad_row sums a
  // channel (so both layouts give the same bits); width ≤ 64. Present with the direct
  // weight-gradient kernel (which is what reads a pixel-major dY).
  void (*bias_grad_pixel_major)(const float* rows, int batch, int pixels, int width, float* db);
  // Channel-major (O, N·P) → NCHW (N, O, P) for n samples. Optional.
  void (*channel_major_to_nchw)(const float* cm, int batch, int channels, int pixels, float* y);
};

// Below this many flops a product stays on the calling thread: waking a worker costs a few
// microseconds, which is the whole product at these sizes.
inline constexpr double kParallelFlops = 4.0e6;

// The table of a backend of this build (nets/backends.cpp, generic code: taking a kernel's
// address runs none of it). Checked: avx512 and avx2 exist only in x86 builds. It does not
// check the CPU: nets::Compute does.
const Backend& backend_for(Isa isa);

// For backend sources, which must not use ALVINN_CHECK (its reporting function is inline):
// reports file and line and aborts.
[[noreturn]] void backend_check_failed(const char* expr, const char* file, int line);

}  // namespace detail
}  // namespace alvinn::nets

// ALVINN_CHECK for backend sources (see detail::backend_check_failed).
#define ALVINN_BACKEND_CHECK(cond) \
  ((cond) ? (void)0 : ::alvinn::nets::detail::backend_check_failed(#cond, __FILE__, __LINE__))
