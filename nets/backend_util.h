#pragma once
// Internal to the backend sources (nets/avx512/, nets/avx2/): integer helpers in place of
// std::min/std::max/std::clamp, which a backend source must not instantiate (nets/backend.h
// says why). Everything here has internal linkage: each source gets its own copy.

namespace alvinn::nets {
namespace {

constexpr int imin(int a, int b) { return a < b ? a : b; }
constexpr int imax(int a, int b) { return a < b ? b : a; }
constexpr int iclamp(int x, int lo, int hi) { return x < lo ? lo : x > hi ? hi : x; }

// dst[0:count] = src[0:count] (no overlap), a plain loop the compiler vectorises for the
// source's instruction set.
inline void copy_floats(float* dst, const float* src, long count) {
  for (long i = 0; i < count; ++i) dst[i] = src[i];
}

}  // namespace
}  // namespace alvinn::nets
