// Conv2d's passes over its gradients and outputs with AVX-512 vectors (their portable forms
// and contracts are in nets/conv2d.cpp and nets/backend.h): the bias gradient summed in 16
// lanes (one fixed order for a shape, and not one serial chain of adds, which was most of
// conv1's backward), and row copies inline instead of a library call per row.

#include "nets/avx512/kernels.h"
#include "nets/avx512/simd.h"

namespace alvinn::nets::avx512 {

float gather_grad_row(const float* dy, const float* y, std::ptrdiff_t stride, int samples,
                      int pixels, float* dst) {
  __m512 sum = _mm512_setzero_ps();
  const __m512 zero = _mm512_setzero_ps();
  for (int s = 0; s < samples; ++s) {
    const float* src = dy + s * stride;
    const float* ys = y != nullptr ? y + s * stride : nullptr;
    float* d = dst + static_cast<std::ptrdiff_t>(s) * pixels;
    for (int p = 0; p < pixels; p += 16) {
      const __mmask16 m = lanes(pixels - p);
      __m512 v = _mm512_maskz_loadu_ps(m, src + p);
      if (ys != nullptr) {
        v = _mm512_maskz_mov_ps(
            _mm512_cmp_ps_mask(_mm512_maskz_loadu_ps(m, ys + p), zero, _CMP_GT_OQ), v);
      }
      _mm512_mask_storeu_ps(d + p, m, v);
      sum = _mm512_add_ps(sum, v);
    }
  }
  return _mm512_reduce_add_ps(sum);
}

void bias_grad_pixel_major(const float* rows, int batch, int pixels, int width, float* db) {
  // 16 lane sums, lane l taking each sample's pixels l, l + 16, … in order (and + 0 for the
  // lanes past a sample's last pixel), then one reduction of the 16 lanes: the order of
  // gather_grad_row, so both layouts give the same bits.
  ALVINN_BACKEND_CHECK(width <= 64);
  float lane[16][64] = {};
  for (int s = 0; s < batch; ++s) {
    for (int p = 0; p < pixels; ++p, rows += width) {
      float* sum = lane[p % 16];
      for (int o = 0; o < width; ++o) sum[o] += rows[o];
    }
    for (int l = pixels % 16; l != 0 && l < 16; ++l) {
      for (int o = 0; o < width; ++o) lane[l][o] += 0.0f;
    }
  }
  for (int o = 0; o < width; ++o) {
    alignas(64) float v[16];
    for (int l = 0; l < 16; ++l) v[l] = lane[l][o];
    db[o] = _mm512_reduce_add_ps(_mm512_load_ps(v));
  }
}

void channel_major_to_nchw(const float* cm, int batch, int channels, int pixels, float* y) {
  const std::ptrdiff_t cols = static_cast<std::ptrdiff_t>(batch) * pixels;
  for (int s = 0; s < batch; ++s) {
    for (int o = 0; o < channels; ++o) {
      // One row of one output plane (9–182 floats here), copied inline.
      float* dst = y + (static_cast<std::ptrdiff_t>(s) * channels + o) * pixels;
      const float* src = cm + o * cols + static_cast<std::ptrdiff_t>(s) * pixels;
      int p = 0;
      for (; p + 16 <= pixels; p += 16) _mm512_storeu_ps(dst + p, _mm512_loadu_ps(src + p));
      if (p < pixels) {
        const __mmask16 tail = lanes(pixels - p);
        _mm512_mask_storeu_ps(dst + p, tail, _mm512_maskz_loadu_ps(tail, src + p));
      }
    }
  }
}

}  // namespace alvinn::nets::avx512
