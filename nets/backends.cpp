// The kernel tables of the backends of this build (nets/backend.h). Generic code: it takes
// the kernels' addresses and runs none of them.

#include <cstdio>
#include <cstdlib>

#include "common/error.h"
#include "nets/backend.h"
#include "nets/eigen/kernels.h"
#if defined(ALVINN_X86_BACKENDS)
#include "nets/avx2/kernels.h"
#include "nets/avx512/kernels.h"
#endif

namespace alvinn::nets::detail {
namespace {

#if defined(ALVINN_X86_BACKENDS)

constexpr Backend kAvx512{
    .name = "avx512",
    .mr = avx512::kMr,
    .nr = avx512::kNr,
    .micro_kernel = &avx512::micro_kernel,
    .micro_kernel_in_place_a = &avx512::micro_kernel_in_place_a,
    .pack_a = &avx512::pack_a,
    .pack_b = &avx512::pack_b,
    .direct_columns = &avx512::direct_columns,
    .product = nullptr,
    // The dot and row kernels sum in orders of their own.
    .stored_products_have_packed_bits = false,
    .im2col = &avx512::im2col,
    .col2im = &avx512::col2im,
    .col2im_pixel_major = &avx512::col2im_pixel_major,
    .col2im_pixel_major_to_pixel_major = &avx512::col2im_pixel_major_to_pixel_major,
    .forward_panel_packer = &avx512::forward_panel_packer,
    .transposed_panel_packer = &avx512::transposed_panel_packer,
    .implicit_im2col_is_fast = &avx512::implicit_im2col_is_fast,
    .transpose = &avx512::transpose,
    .direct_forward_supported = &avx512::direct_forward_supported,
    .direct_forward_scratch = &avx512::direct_forward_scratch,
    .direct_forward = &avx512::direct_forward,
    .direct_weight_grad_supported = &avx512::direct_weight_grad_supported,
    .direct_weight_grad_scratch = &avx512::direct_weight_grad_scratch,
    .direct_weight_grad = &avx512::direct_weight_grad,
    .gather_grad_row = &avx512::gather_grad_row,
    .bias_grad_pixel_major = &avx512::bias_grad_pixel_major,
    .channel_major_to_nchw = &avx512::channel_major_to_nchw,
};

constexpr Backend kAvx2{
    .name = "avx2",
    .mr = avx2::kMr,
    .nr = avx2::kNr,
    .micro_kernel = &avx2::micro_kernel,
    .micro_kernel_in_place_a = nullptr,
    .pack_a = &avx2::pack_a,
    .pack_b = &avx2::pack_b,
    .direct_columns = &avx2::direct_columns,
    .product = nullptr,
    // The row kernel sums as the packed path does.
    .stored_products_have_packed_bits = true,
    .im2col = &avx2::im2col,
    .col2im = nullptr,
    .col2im_pixel_major = &avx2::col2im_pixel_major,
    .col2im_pixel_major_to_pixel_major = nullptr,
    .forward_panel_packer = nullptr,
    .transposed_panel_packer = nullptr,
    .implicit_im2col_is_fast = nullptr,
    .transpose = &avx2::transpose,
    .direct_forward_supported = &avx2::direct_forward_supported,
    .direct_forward_scratch = &avx2::direct_forward_scratch,
    .direct_forward = &avx2::direct_forward,
    .direct_weight_grad_supported = nullptr,
    .direct_weight_grad_scratch = nullptr,
    .direct_weight_grad = nullptr,
    .gather_grad_row = nullptr,
    .bias_grad_pixel_major = nullptr,
    .channel_major_to_nchw = nullptr,
};

#endif

// Eigen's GEMM and nets' portable code for everything else. The implicit panels it is asked
// for (nets/gemm.h's PanelSource entry point) are packed 16 wide and gathered into a matrix.
constexpr Backend kEigen{
    .name = "eigen",
    .mr = 0,
    .nr = 16,
    .micro_kernel = nullptr,
    .micro_kernel_in_place_a = nullptr,
    .pack_a = nullptr,
    .pack_b = nullptr,
    .direct_columns = nullptr,
    .product = &eigen::product,
    .stored_products_have_packed_bits = false,
    .im2col = nullptr,
    .col2im = nullptr,
    .col2im_pixel_major = nullptr,
    .col2im_pixel_major_to_pixel_major = nullptr,
    .forward_panel_packer = nullptr,
    .transposed_panel_packer = nullptr,
    .implicit_im2col_is_fast = nullptr,
    .transpose = nullptr,
    .direct_forward_supported = nullptr,
    .direct_forward_scratch = nullptr,
    .direct_forward = nullptr,
    .direct_weight_grad_supported = nullptr,
    .direct_weight_grad_scratch = nullptr,
    .direct_weight_grad = nullptr,
    .gather_grad_row = nullptr,
    .bias_grad_pixel_major = nullptr,
    .channel_major_to_nchw = nullptr,
};

}  // namespace

const Backend& backend_for(Isa isa) {
  switch (isa) {
#if defined(ALVINN_X86_BACKENDS)
    case Isa::kAvx512:
      return kAvx512;
    case Isa::kAvx2:
      return kAvx2;
#endif
    case Isa::kEigen:
      return kEigen;
    default:
      break;
  }
  alvinn::detail::check_failed("isa", __FILE__, __LINE__, "no such backend in this build");
}

void backend_check_failed(const char* expr, const char* file, int line) {
  alvinn::detail::check_failed(expr, file, line, "");
}

}  // namespace alvinn::nets::detail
