#pragma once
// The AVX2 backend's vector vocabulary, for its sources only (they are compiled with the
// x86-64-v3 flags, nets/CMakeLists.txt): the Simd operations the kernels written against a
// vector width use (nets/direct_forward.h), partial vectors (the first n of 8 float lanes)
// and the 8 × 8 register transpose. AMD's masked store (vmaskmovps) costs about ten plain
// stores (it was most of the time of small GEMM tiles on Zen 3), so partial stores here are
// plain 4-, 2- and 1-float stores; masked loads are cheap and stay. Internal linkage
// throughout.

#if !defined(__AVX2__) || !defined(__FMA__) || defined(__AVX512F__)
#error "nets/avx2 sources are compiled with the AVX2 (x86-64-v3) flags and without AVX-512"
#endif

#include <immintrin.h>

#include <cstddef>

namespace alvinn::nets::avx2 {
namespace {

// Lanes x < n all ones (the mask of _mm256_maskload_ps), for any n.
inline __m256i first_lanes(int n) {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

// src[0:n] into the first n lanes, zeros after; src[n:8] is not read (n ≥ 0).
inline __m256 load_first(const float* src, int n) {
  return n >= 8 ? _mm256_loadu_ps(src) : _mm256_maskload_ps(src, first_lanes(n));
}

// dst[0:n] = the first n lanes of v; dst[n:8] is not written (n ≥ 0).
inline void store_first(float* dst, __m256 v, int n) {
  if (n >= 8) {
    _mm256_storeu_ps(dst, v);
    return;
  }
  __m128 part = _mm256_castps256_ps128(v);
  if (n >= 4) {
    _mm_storeu_ps(dst, part);
    part = _mm256_extractf128_ps(v, 1);
    dst += 4;
    n -= 4;
  }
  if (n >= 2) {
    _mm_storel_pi(reinterpret_cast<__m64*>(dst), part);
    part = _mm_movehl_ps(part, part);
    dst += 2;
    n -= 2;
  }
  if (n == 1) _mm_store_ss(dst, part);
}

// The vector operations of kernels written once for any width (nets/direct_forward.h).
struct Simd {
  using Vec = __m256;
  using Mask = __m256i;  // all ones in the lanes to load or store
  static constexpr int kLanes = 8;
  static constexpr int kRegisters = 16;
  static Mask all() { return _mm256_set1_epi32(-1); }
  static Mask first(int n) { return first_lanes(n); }
  static Vec zero() { return _mm256_setzero_ps(); }
  static Vec load(const float* p) { return _mm256_load_ps(p); }  // 32-byte aligned
  static Vec maskz_loadu(Mask m, const float* p) { return _mm256_maskload_ps(p, m); }
  // m holds the first n lanes: plain stores of n floats (see above).
  static void mask_storeu(float* p, Mask m, Vec v) {
    store_first(p, v, __builtin_popcount(_mm256_movemask_ps(_mm256_castsi256_ps(m))));
  }
  static Vec set1(float x) { return _mm256_set1_ps(x); }
  static Vec fmadd(Vec a, Vec b, Vec c) { return _mm256_fmadd_ps(a, b, c); }
  static Vec add(Vec a, Vec b) { return _mm256_add_ps(a, b); }
  static Vec max(Vec a, Vec b) { return _mm256_max_ps(a, b); }
};

// r[i] (row i, 8 lanes) becomes column i: afterwards r[j] holds the old lane j of every row.
// Interleave row pairs within each 128-bit lane, then pairs of pairs, then swap halves.
inline void transpose8(__m256 r[8]) {
  __m256 t[8];
  for (int i = 0; i < 8; i += 2) {
    t[i] = _mm256_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
  }
  // u[4h + x]: column x (low 128 bits) and x + 4 (high) of rows 4h .. 4h+3.
  __m256 u[8];
  for (int i = 0; i < 8; i += 4) {
    u[i] = _mm256_shuffle_ps(t[i], t[i + 2], 0x44);
    u[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], 0xee);
    u[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0x44);
    u[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0xee);
  }
  for (int i = 0; i < 4; ++i) {
    r[i] = _mm256_permute2f128_ps(u[i], u[i + 4], 0x20);
    r[i + 4] = _mm256_permute2f128_ps(u[i], u[i + 4], 0x31);
  }
}

// A rows × cols block (rows, cols ≤ 8; the rest reads as zero) of a row-major matrix,
// transposed: out[x] holds column x, one lane per row.
inline void load_transposed_8x8(const float* src, std::ptrdiff_t ld, int rows, int cols,
                                __m256 out[8]) {
  for (int i = 0; i < 8; ++i) {
    out[i] = i < rows ? load_first(src + i * ld, cols) : _mm256_setzero_ps();
  }
  transpose8(out);
}

}  // namespace
}  // namespace alvinn::nets::avx2
