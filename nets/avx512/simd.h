#pragma once
// The AVX-512 backend's vector vocabulary, for its sources only (they are compiled with the
// x86-64-v4 flags, nets/CMakeLists.txt): the Simd operations the kernels written against a
// vector width use (nets/direct_forward.h), the lane masks, and the 16 × 16 register
// transposes of the packers and nets::transpose. Internal linkage throughout.

#if !defined(__AVX512F__) || !defined(__AVX512VL__) || !defined(__FMA__)
#error "nets/avx512 sources are compiled with the AVX-512 (x86-64-v4) flags only"
#endif

// GCC 12's AVX-512 shuffle intrinsics self-initialise a dummy operand (`__m512 __Y = __Y;`)
// and, once inlined, trip -Wuninitialized (GCC bug 105593); the value is never used.
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>

#include <cstddef>

namespace alvinn::nets::avx512 {
namespace {

// The mask of the first `count` of 16 lanes (none for count ≤ 0, all for count ≥ 16).
inline __mmask16 lanes(int count) {
  return count <= 0    ? static_cast<__mmask16>(0)
         : count >= 16 ? static_cast<__mmask16>(0xffff)
                       : static_cast<__mmask16>((1u << count) - 1u);
}

// The vector operations of kernels written once for any width (nets/direct_forward.h).
struct Simd {
  using Vec = __m512;
  using Mask = __mmask16;
  static constexpr int kLanes = 16;
  static constexpr int kRegisters = 32;
  static Mask all() { return static_cast<Mask>(0xffff); }
  static Mask first(int n) { return lanes(n); }
  static Vec zero() { return _mm512_setzero_ps(); }
  static Vec load(const float* p) { return _mm512_load_ps(p); }  // 64-byte aligned
  static Vec maskz_loadu(Mask m, const float* p) { return _mm512_maskz_loadu_ps(m, p); }
  static void mask_storeu(float* p, Mask m, Vec v) { _mm512_mask_storeu_ps(p, m, v); }
  static Vec set1(float x) { return _mm512_set1_ps(x); }
  static Vec fmadd(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
  static Vec add(Vec a, Vec b) { return _mm512_add_ps(a, b); }
  static Vec max(Vec a, Vec b) { return _mm512_max_ps(a, b); }
};

// r[i] (row i, 16 lanes) becomes column i: afterwards r[j] holds the old lane j of every row.
// Four rounds: interleave pairs of rows, then pairs of pairs (64-bit), then 128-bit lanes
// twice.
inline void transpose16(__m512 r[16]) {
  __m512 t[16];
  for (int i = 0; i < 16; i += 2) {
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 16; i += 4) {
    r[i] = _mm512_shuffle_ps(t[i], t[i + 2], 0x44);
    r[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], 0xee);
    r[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0x44);
    r[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0xee);
  }
  for (int h = 0; h < 16; h += 8) {
    for (int i = 0; i < 4; ++i) {
      t[h + i] = _mm512_shuffle_f32x4(r[h + i], r[h + i + 4], 0x88);
      t[h + i + 4] = _mm512_shuffle_f32x4(r[h + i], r[h + i + 4], 0xdd);
    }
  }
  for (int i = 0; i < 8; ++i) {
    r[i] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0x88);
    r[i + 8] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0xdd);
  }
}

// Loads a rows × cols block (rows, cols ≤ 16; the rest reads as zero) of a row-major
// matrix and transposes it: out[x] holds column x of the block, one lane per row.
inline void load_transposed_16x16(const float* src, std::ptrdiff_t ld, int rows, int cols,
                                  __m512 out[16]) {
  const __mmask16 mask = lanes(cols);
  for (int i = 0; i < 16; ++i) {
    out[i] = i < rows ? _mm512_maskz_loadu_ps(mask, src + i * ld) : _mm512_setzero_ps();
  }
  transpose16(out);
}

}  // namespace
}  // namespace alvinn::nets::avx512
