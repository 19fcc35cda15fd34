#include "nets/conv_direct.h"

#include "common/error.h"
#include "nets/backend.h"
#include "nets/compute.h"

namespace alvinn::nets {

bool direct_forward_supported(const Compute& cx, const ConvGeometry& g) {
  const detail::Backend& be = cx.backend();
  return be.direct_forward_supported != nullptr && be.direct_forward_supported(g);
}

std::size_t conv_forward_direct_scratch(const Compute& cx, const ConvGeometry& g) {
  return direct_forward_supported(cx, g) ? cx.backend().direct_forward_scratch(g) : 0;
}

void conv_forward_direct(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                         bool input_pixel_major, const float* weights, const float* bias, bool relu,
                         float* rows, float* y, float* scratch) {
  ALVINN_CHECK(direct_forward_supported(cx, g) && batch >= 1);
  cx.backend().direct_forward(cx, g, batch, input, input_pixel_major, weights, bias, relu, rows, y,
                              scratch);
}

bool direct_weight_grad_supported(const Compute& cx, const ConvGeometry& g,
                                  bool input_pixel_major) {
  const detail::Backend& be = cx.backend();
  return be.direct_weight_grad_supported != nullptr &&
         be.direct_weight_grad_supported(g, input_pixel_major);
}

std::size_t conv_weight_grad_direct_scratch(const Compute& cx, const ConvGeometry& g, int batch,
                                            bool input_pixel_major) {
  if (!direct_weight_grad_supported(cx, g, input_pixel_major)) return 0;
  return cx.backend().direct_weight_grad_scratch(g, batch, input_pixel_major);
}

void conv_weight_grad_direct(const Compute& cx, const ConvGeometry& g, int batch,
                             const float* input, bool input_pixel_major, const float* dy_pm,
                             float* dw, float* scratch) {
  ALVINN_CHECK(direct_weight_grad_supported(cx, g, input_pixel_major) && batch >= 1);
  cx.backend().direct_weight_grad(cx, g, batch, input, input_pixel_major, dy_pm, dw, scratch);
}

}  // namespace alvinn::nets
