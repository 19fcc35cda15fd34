#include "nets/conv_direct.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "common/error.h"
#include "nets/avx2_lanes.h"
#include "nets/gemm.h"
#include "nets/gemm_threads.h"
#include "nets/transpose.h"

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
// The forward kernels: AVX-512, or AVX2 + FMA with the same code at 8 lanes.
#define ALVINN_DIRECT_FORWARD 1
#endif

namespace alvinn::nets {
namespace {

#if defined(__AVX512F__)

// The vector operations the forward kernels use, for this build's instruction set.
struct Simd {
  using Vec = __m512;
  using Mask = __mmask16;
  static constexpr int kLanes = 16;
  static constexpr int kRegisters = 32;
  static Mask all() { return static_cast<Mask>(0xffff); }
  static Vec zero() { return _mm512_setzero_ps(); }
  static Vec load(const float* p) { return _mm512_load_ps(p); }  // 64-byte aligned
  static Vec maskz_loadu(Mask m, const float* p) { return _mm512_maskz_loadu_ps(m, p); }
  static void mask_storeu(float* p, Mask m, Vec v) { _mm512_mask_storeu_ps(p, m, v); }
  static Vec set1(float x) { return _mm512_set1_ps(x); }
  static Vec fmadd(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
  static Vec add(Vec a, Vec b) { return _mm512_add_ps(a, b); }
  static Vec max(Vec a, Vec b) { return _mm512_max_ps(a, b); }
};

#elif defined(ALVINN_DIRECT_FORWARD)

struct Simd {
  using Vec = __m256;
  using Mask = __m256i;  // all ones in the lanes to load or store
  static constexpr int kLanes = 8;
  static constexpr int kRegisters = 16;
  static Mask all() { return _mm256_set1_epi32(-1); }
  static Vec zero() { return _mm256_setzero_ps(); }
  static Vec load(const float* p) { return _mm256_load_ps(p); }  // 32-byte aligned
  static Vec maskz_loadu(Mask m, const float* p) { return _mm256_maskload_ps(p, m); }
  // m holds the first n lanes: plain stores of n floats (see nets/avx2_lanes.h).
  static void mask_storeu(float* p, Mask m, Vec v) {
    detail::store_first(p, v, __builtin_popcount(_mm256_movemask_ps(_mm256_castsi256_ps(m))));
  }
  static Vec set1(float x) { return _mm256_set1_ps(x); }
  static Vec fmadd(Vec a, Vec b, Vec c) { return _mm256_fmadd_ps(a, b, c); }
  static Vec add(Vec a, Vec b) { return _mm256_add_ps(a, b); }
  static Vec max(Vec a, Vec b) { return _mm256_max_ps(a, b); }
};

#endif

#if defined(ALVINN_DIRECT_FORWARD)

using Vec = Simd::Vec;
using Mask = Simd::Mask;
constexpr int kLanes = Simd::kLanes;
constexpr int kMaxVectors = 64 / kLanes;  // out_c ≤ 64

// The lanes of the last vector of out_c channels that hold channels.
inline Mask last_lanes(int out_c) {
  const int rem = out_c % kLanes;
#if defined(__AVX512F__)
  return rem == 0 ? static_cast<__mmask16>(0xffff) : static_cast<__mmask16>((1u << rem) - 1u);
#else
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(rem == 0 ? kLanes : rem),
                            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
#endif
}

int vectors(const ConvGeometry& g) { return (g.out_c + kLanes - 1) / kLanes; }

// Floats between neighbours of the input along each axis, for NCHW or pixel-major (NHWC).
struct Strides {
  int sample, channel, row, column;
};
Strides input_strides(const ConvGeometry& g, bool pixel_major) {
  const int plane = g.in_h * g.in_w;
  if (pixel_major) return {plane * g.in_c, 1, g.in_w * g.in_c, g.in_c};
  return {plane * g.in_c, plane, g.in_w, 1};
}

#endif  // ALVINN_DIRECT_FORWARD

#if defined(__AVX512F__)

constexpr int kMaxKernelW = 7;

// Tap groups (runs of kw consecutive input floats: a kernel row, or a run of channels) per
// register tile: kw·kV accumulators each, with kV vectors of dY and one broadcast in flight
// (32 zmm registers in all).
constexpr int weight_grad_groups(int kw, int v) {
  const int groups = (32 - v - 1) / (kw * v);
  return groups < 1 ? 0 : groups > 3 ? 3 : groups;
}

// One register tile of the weight gradient, transposed: out[(g·kKw + r)·ldo + o] =
// Σ_kk base[g][pixel[kk] + r] · dy[kk·ldd + o] for kG groups of kKw taps at consecutive
// input floats (base[g] points at group g's first tap), taps r of each, all out_c (kV vectors, the
// last masked by `last`) output channels, over one block of pixels: the block's sum runs from zero
// with the pixels in order, then out = sum (first block) or sum + out, + 0 (as the GEMM's store,
// which turns −0 into +0): the GEMM's operations, so the GEMM's bits.
template <int kKw, int kG, int kV>
void weight_grad_tile(const float* const* base, const int* pixel, int count, const float* dy,
                      int ldd, __mmask16 last, float* out, int ldo, bool first) {
  __m512 acc[kG * kKw][kV];
#pragma GCC unroll 32
  for (int r = 0; r < kG * kKw; ++r) {
#pragma GCC unroll 4
    for (int v = 0; v < kV; ++v) acc[r][v] = _mm512_setzero_ps();
  }
  const float* b0 = base[0];
  const float* b1 = kG > 1 ? base[1] : base[0];
  const float* b2 = kG > 2 ? base[2] : base[0];
  for (int kk = 0; kk < count; ++kk, dy += ldd) {
    __m512 d[kV];
#pragma GCC unroll 4
    for (int v = 0; v < kV; ++v) {
      d[v] = v + 1 < kV ? _mm512_loadu_ps(dy + 16 * v) : _mm512_maskz_loadu_ps(last, dy + 16 * v);
    }
    const int at = pixel[kk];
    const float* rows[3] = {b0 + at, b1 + at, b2 + at};
#pragma GCC unroll 3
    for (int g = 0; g < kG; ++g) {
#pragma GCC unroll 8
      for (int r = 0; r < kKw; ++r) {
        const __m512 x = _mm512_set1_ps(rows[g][r]);
#pragma GCC unroll 4
        for (int v = 0; v < kV; ++v)
          acc[g * kKw + r][v] = _mm512_fmadd_ps(x, d[v], acc[g * kKw + r][v]);
      }
    }
  }
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 32
  for (int r = 0; r < kG * kKw; ++r) {
#pragma GCC unroll 4
    for (int v = 0; v < kV; ++v) {
      float* o = out + r * ldo + 16 * v;
      const __m512 sum = first ? acc[r][v] : _mm512_add_ps(_mm512_load_ps(o), acc[r][v]);
      _mm512_store_ps(o, _mm512_add_ps(sum, zero));
    }
  }
}

using TileFn = void (*)(const float* const*, const int*, int, const float*, int, __mmask16, float*,
                        int, bool);

template <int kKw, int kV>
constexpr TileFn tile_for() {
  if constexpr (weight_grad_groups(kKw, kV) == 0) {
    return nullptr;
  } else {
    return &weight_grad_tile<kKw, weight_grad_groups(kKw, kV), kV>;
  }
}

template <int... kW>
constexpr auto tile_table(std::integer_sequence<int, kW...>) {
  struct Table {
    TileFn fn[kMaxKernelW + 1][kMaxVectors + 1];
  } t{};
  ((t.fn[kW + 1][1] = tile_for<kW + 1, 1>(), t.fn[kW + 1][2] = tile_for<kW + 1, 2>(),
    t.fn[kW + 1][3] = tile_for<kW + 1, 3>(), t.fn[kW + 1][4] = tile_for<kW + 1, 4>()),
   ...);
  return t;
}

constexpr auto kTiles = tile_table(std::make_integer_sequence<int, kMaxKernelW>{});

// Input channels per weight-gradient group on pixel-major input (consecutive channels of
// one kernel tap, consecutive floats): the most, up to kMaxKernelW, that divides in_c and
// has a tile; 0 if none.
int channel_chunk(const ConvGeometry& g) {
  for (int r = std::min(kMaxKernelW, g.in_c); r >= 2; --r) {
    if (g.in_c % r == 0 && kTiles.fn[r][vectors(g)] != nullptr) return r;
  }
  return 0;
}

// A weight-gradient group: `run` taps at consecutive input floats (one kernel row on NCHW
// input, `run` consecutive channels of one tap on pixel-major input). Group q's input
// offset and its taps' indices.
struct TapGroups {
  const ConvGeometry* g;
  bool pixel_major;
  int run;
  int count;
  int offset(int q) const {
    const Strides st = input_strides(*g, pixel_major);
    if (!pixel_major) return (q / g->kernel_h) * st.channel + (q % g->kernel_h) * st.row;
    const int chunks = g->in_c / run;
    const int tap = q / chunks;  // i·kernel_w + j
    return (tap / g->kernel_w) * st.row + (tap % g->kernel_w) * st.column + (q % chunks) * run;
  }
  int tap(int q, int r) const {
    if (!pixel_major) return q * g->kernel_w + r;
    const int chunks = g->in_c / run;
    const int t = q / chunks, c = q % chunks * run + r;
    return (c * g->kernel_h + t / g->kernel_w) * g->kernel_w + t % g->kernel_w;
  }
};

TapGroups tap_groups(const ConvGeometry& g, bool pixel_major) {
  if (!pixel_major) return {&g, false, g.kernel_w, g.in_c * g.kernel_h};
  const int run = channel_chunk(g);
  return {&g, true, run, run == 0 ? 0 : g.kernel_h * g.kernel_w * g.in_c / run};
}

struct WeightGradJob {
  const ConvGeometry* g;
  TapGroups taps;
  TileFn tile;
  int groups;  // tap groups per tile
  int tiles;   // ceil(taps.count / groups)
  int tasks;
  const float* input;
  const int* pixel;  // input offset of each output pixel's top-left tap
  int pixels;        // batch·out_h·out_w
  const float* dy;
  float* dwt;  // (tiles·groups·taps.run) × (vectors·16): the transposed gradient
};

void weight_grad_task(void* ctx, int t) {
  const WeightGradJob& job = *static_cast<const WeightGradJob*>(ctx);
  const ConvGeometry& g = *job.g;
  const int ldo = vectors(g) * 16;
  const __mmask16 last = last_lanes(g.out_c);
  const int first = job.tiles * t / job.tasks;
  const int end = job.tiles * (t + 1) / job.tasks;
  // Pixels in the GEMM's k blocks (gemm_k_block: 288–376 pixels here, their dY rows
  // 30–55 KiB) so that every element sums as the im2col GEMM summed it.
  const int block = gemm_k_block(job.pixels);
  for (int p0 = 0; p0 < job.pixels; p0 += block) {
    const int count = std::min(block, job.pixels - p0);
    for (int tile = first; tile < end; ++tile) {
      const float* base[3];
      for (int k = 0; k < 3; ++k) {
        // Groups past the last one read group 0 again; their rows of dwt are not used.
        int q = tile * job.groups + k;
        if (q >= job.taps.count || k >= job.groups) q = 0;
        base[k] = job.input + job.taps.offset(q);
      }
      job.tile(base, job.pixel + p0, count, job.dy + static_cast<std::ptrdiff_t>(p0) * g.out_c,
               g.out_c, last,
               job.dwt + static_cast<std::ptrdiff_t>(tile) * job.groups * job.taps.run * ldo, ldo,
               p0 == 0);
    }
  }
}

#endif  // __AVX512F__

#if defined(ALVINN_DIRECT_FORWARD)

// ---- forward ----------------------------------------------------------------------------

// Output pixels per register tile row group ("piece": consecutive pixels of one output row)
// for kV vectors of channels: kR·kV accumulators per piece, kV weight vectors and one
// broadcast in flight.
constexpr int max_piece(int v) { return (Simd::kRegisters - v - 1) / v; }
constexpr int kMaxPiece = 8;
constexpr int forward_groups(int r, int v) {
  const int g = max_piece(v) / r;
  return g > 3 ? 3 : g;
}

// One register tile of the forward: kG pieces of kR output pixels, all channels, over one
// block of taps: sum = Σ_kk base[g][tap[kk] + r·step] · wt[kk·ldw + o] (step = kSw, or the
// argument when kSw is 0) from zero with the
// taps in order (wt: the transposed weights, zero-padded to ldw = 16·kV columns), then
// out[g][r·ldo + o] = sum (first block) or sum + out, then + bias[o] on the last block,
// + 0, and the ReLU: the GEMM's store, so the GEMM's bits (nets/gemm.h, gemm_k_block).
template <int kSw, int kR, int kG, int kV>
void forward_tile(const float* const* base, int step, const int* tap, int taps, const float* wt,
                  int ldw, const float* bias, bool relu, bool first, bool final, Mask last,
                  float* const* out, int ldo) {
  const int rs = kSw > 0 ? kSw : step;
  Vec acc[kG * kR][kV];
#pragma GCC unroll 32
  for (int r = 0; r < kG * kR; ++r) {
#pragma GCC unroll 8
    for (int v = 0; v < kV; ++v) acc[r][v] = Simd::zero();
  }
  const float* b0 = base[0];
  const float* b1 = kG > 1 ? base[1] : base[0];
  const float* b2 = kG > 2 ? base[2] : base[0];
  for (int kk = 0; kk < taps; ++kk, wt += ldw) {
    Vec w[kV];
#pragma GCC unroll 8
    for (int v = 0; v < kV; ++v) w[v] = Simd::load(wt + kLanes * v);
    const int at = tap[kk];
    const float* rows[3] = {b0 + at, b1 + at, b2 + at};
#pragma GCC unroll 3
    for (int g = 0; g < kG; ++g) {
#pragma GCC unroll 8
      for (int r = 0; r < kR; ++r) {
        const Vec x = Simd::set1(rows[g][r * rs]);
#pragma GCC unroll 8
        for (int v = 0; v < kV; ++v) acc[g * kR + r][v] = Simd::fmadd(x, w[v], acc[g * kR + r][v]);
      }
    }
  }
  const Vec zero = Simd::zero();
#pragma GCC unroll 3
  for (int g = 0; g < kG; ++g) {
#pragma GCC unroll 8
    for (int r = 0; r < kR; ++r) {
#pragma GCC unroll 8
      for (int v = 0; v < kV; ++v) {
        float* o = out[g] + r * ldo + kLanes * v;
        const Mask m = v + 1 < kV ? Simd::all() : last;
        Vec t = acc[g * kR + r][v];
        if (!first) t = Simd::add(Simd::maskz_loadu(m, o), t);
        if (final) t = Simd::add(t, Simd::load(bias + kLanes * v));
        t = Simd::add(t, zero);
        if (final && relu) t = Simd::max(t, zero);
        Simd::mask_storeu(o, m, t);
      }
    }
  }
}

using ForwardFn = void (*)(const float* const*, int, const int*, int, const float*, int,
                           const float*, bool, bool, bool, Mask, float* const*, int);

template <int kSw, int kR, int kV>
constexpr ForwardFn forward_for() {
  if constexpr (kR > max_piece(kV) || forward_groups(kR, kV) < 1) {
    return nullptr;
  } else {
    return &forward_tile<kSw, kR, forward_groups(kR, kV), kV>;
  }
}

template <int kSw, int... kR>
constexpr void fill_forward(ForwardFn (&fn)[kMaxPiece + 1][kMaxVectors + 1],
                            std::integer_sequence<int, kR...>) {
  ((fn[kR + 1][1] = forward_for<kSw, kR + 1, 1>(), fn[kR + 1][2] = forward_for<kSw, kR + 1, 2>(),
    fn[kR + 1][3] = forward_for<kSw, kR + 1, 3>(), fn[kR + 1][4] = forward_for<kSw, kR + 1, 4>()),
   ...);
  if constexpr (kMaxVectors > 4) {
    ((fn[kR + 1][5] = forward_for<kSw, kR + 1, 5>(), fn[kR + 1][6] = forward_for<kSw, kR + 1, 6>(),
      fn[kR + 1][7] = forward_for<kSw, kR + 1, 7>(), fn[kR + 1][8] = forward_for<kSw, kR + 1, 8>()),
     ...);
  }
}

constexpr auto forward_table() {
  struct Table {
    // [column step: 0 = any, given at run time; 1, 2][piece][vectors]
    ForwardFn fn[3][kMaxPiece + 1][kMaxVectors + 1];
  } t{};
  fill_forward<0>(t.fn[0], std::make_integer_sequence<int, kMaxPiece>{});
  fill_forward<1>(t.fn[1], std::make_integer_sequence<int, kMaxPiece>{});
  fill_forward<2>(t.fn[2], std::make_integer_sequence<int, kMaxPiece>{});
  return t;
}

constexpr auto kForward = forward_table();

// Piece length for output rows of ow pixels, ≤ ow and as long as the registers allow. A
// row's last piece is shifted left to end at the row's end, recomputing a few pixels, so
// the length that recomputes fewest wins (14 → 2 × 7, not 8 + 8), then the longer one.
int piece_length(const ConvGeometry& g) {
  const int ow = g.out_w();
  const int longest = std::min({ow, max_piece(vectors(g)), kMaxPiece});
  int best = longest;
  for (int r = longest; r >= 2; --r) {
    const int computed = (ow + r - 1) / r * r;
    if (computed < (ow + best - 1) / best * best) best = r;
  }
  return best;
}

struct ForwardJob {
  const ConvGeometry* g;
  ForwardFn tile;
  int piece;   // pixels per piece
  int groups;  // pieces per tile
  int batch;
  int tasks;
  const float* input;
  Strides in;  // the input's layout
  const int* tap;
  const float* wt;
  const float* bias;  // padded to 16·vectors
  bool relu;
  float* rows;  // batch·P × out_c
  float* y;     // NCHW, or null: rows is the output
};

void forward_task(void* ctx, int t) {
  const ForwardJob& job = *static_cast<const ForwardJob*>(ctx);
  const ConvGeometry& g = *job.g;
  const int oh = g.out_h(), ow = g.out_w(), pixels = oh * ow;
  const int per_row = (ow + job.piece - 1) / job.piece;
  const int s0 = job.batch * t / job.tasks, s1 = job.batch * (t + 1) / job.tasks;
  const int pieces = (s1 - s0) * oh * per_row;
  const int ldw = vectors(g) * kLanes;
  const Mask last = last_lanes(g.out_c);
  // A row's last piece, shifted left to end at the row's end, and pieces past the last one
  // (which repeat the first) write to a group's own buffer: pieces never write the same
  // pixel, and the shifted piece's new pixels are copied out after its last k block.
  alignas(64) float own[3][kMaxPiece * kLanes * kMaxVectors] = {};
  const int k = g.col_rows();
  const int k_block = gemm_k_block(k);
  for (int first = 0; first < pieces; first += job.groups) {
    const float* base[3];
    float* out[3];
    float* copy_to[3] = {nullptr, nullptr, nullptr};
    int skip[3] = {0, 0, 0};
    for (int gi = 0; gi < 3; ++gi) {
      const bool real = gi < job.groups && first + gi < pieces;
      const int q = real ? first + gi : first;
      const int row = q / per_row;  // output row within [s0, s1)
      const int s = s0 + row / oh, y = row % oh;
      const int nominal = q % per_row * job.piece;
      const int x = std::min(nominal, ow - job.piece);
      base[gi] = job.input + static_cast<std::ptrdiff_t>(s) * job.in.sample +
                 static_cast<std::ptrdiff_t>(y) * g.stride_h * job.in.row +
                 static_cast<std::ptrdiff_t>(x) * g.stride_w * job.in.column;
      float* dst = job.rows + (static_cast<std::ptrdiff_t>(s) * pixels + y * ow + x) * g.out_c;
      out[gi] = real && x == nominal ? dst : own[gi];
      if (real && x != nominal) {
        skip[gi] = nominal - x;
        copy_to[gi] = dst + static_cast<std::ptrdiff_t>(skip[gi]) * g.out_c;
      }
    }
    for (int p0 = 0; p0 < k; p0 += k_block) {
      const int kc = std::min(k_block, k - p0);
      job.tile(base, g.stride_w * job.in.column, job.tap + p0, kc,
               job.wt + static_cast<std::ptrdiff_t>(p0) * ldw, ldw, job.bias, job.relu, p0 == 0,
               p0 + kc >= k, last, out, g.out_c);
    }
    for (int gi = 0; gi < 3; ++gi) {
      if (copy_to[gi] == nullptr) continue;
      std::copy_n(own[gi] + static_cast<std::ptrdiff_t>(skip[gi]) * g.out_c,
                  (job.piece - skip[gi]) * g.out_c, copy_to[gi]);
    }
  }
  // Pixel-major rows → NCHW, per sample, while they are in cache.
  for (int s = s0; s < s1 && job.y != nullptr; ++s) {
    transpose(job.rows + static_cast<std::ptrdiff_t>(s) * pixels * g.out_c, g.out_c, pixels,
              g.out_c, job.y + static_cast<std::ptrdiff_t>(s) * g.out_c * pixels, pixels);
  }
}

#endif  // ALVINN_DIRECT_FORWARD

}  // namespace

bool direct_forward_supported(const ConvGeometry& g) {
#if defined(ALVINN_DIRECT_FORWARD)
  return g.pad_h == 0 && g.pad_w == 0 && (g.stride_w == 1 || g.stride_w == 2) && g.out_w() >= 2 &&
         g.out_c <= kLanes * kMaxVectors &&
         kForward.fn[g.stride_w][piece_length(g)][vectors(g)] != nullptr &&
         kForward.fn[0][piece_length(g)][vectors(g)] != nullptr;
#else
  (void)g;
  return false;
#endif
}

std::size_t conv_forward_direct_scratch(const ConvGeometry& g) {
  // Transposed weights and the padded bias ((K + 1) × lanes·vectors), then K tap offsets.
#if defined(ALVINN_DIRECT_FORWARD)
  constexpr std::size_t lanes = kLanes;
#else
  constexpr std::size_t lanes = 16;
#endif
  const std::size_t k = static_cast<std::size_t>(g.col_rows());
  const std::size_t ldw = lanes * ((g.out_c + lanes - 1) / lanes);
  return (k + 1) * ldw + (k + 15) / 16 * 16;
}

void conv_forward_direct(const ConvGeometry& g, int batch, const float* input,
                         bool input_pixel_major, const float* weights, const float* bias, bool relu,
                         float* rows, float* y, float* scratch) {
  ALVINN_CHECK(direct_forward_supported(g) && batch >= 1);
#if defined(ALVINN_DIRECT_FORWARD)
  const int k = g.col_rows();
  const int v = vectors(g);
  const int ldw = v * kLanes;
  // Weights transposed (taps × channels), zero-padded to whole vectors; the bias likewise.
  float* wt = scratch;
  for (int t = 0; t < k; ++t) {
    for (int o = g.out_c; o < ldw; ++o) wt[static_cast<std::ptrdiff_t>(t) * ldw + o] = 0.0f;
  }
  transpose(weights, k, g.out_c, k, wt, ldw);
  float* padded_bias = wt + static_cast<std::ptrdiff_t>(k) * ldw;
  for (int o = 0; o < ldw; ++o) padded_bias[o] = o < g.out_c ? bias[o] : 0.0f;
  // The scratch's tail holds ints (written and read only as ints, within this call).
  int* tap = reinterpret_cast<int*>(padded_bias + ldw);
  const Strides in = input_strides(g, input_pixel_major);
  for (int c = 0, t = 0; c < g.in_c; ++c) {
    for (int i = 0; i < g.kernel_h; ++i) {
      for (int j = 0; j < g.kernel_w; ++j) tap[t++] = c * in.channel + i * in.row + j * in.column;
    }
  }
  const int piece = piece_length(g);
  const double flops = 2.0 * batch * g.out_h() * g.out_w() * k * g.out_c;
  const int tasks = std::clamp(flops >= detail::kParallelFlops ? num_threads() : 1, 1, batch);
  // NCHW input steps stride_w floats between a piece's pixels (a constant in the kernel);
  // pixel-major input stride_w·in_c.
  const int step_kind = input_pixel_major ? 0 : g.stride_w;
  ForwardJob job{&g,          kForward.fn[step_kind][piece][v],
                 piece,       forward_groups(piece, v),
                 batch,       tasks,
                 input,       in,
                 tap,         wt,
                 padded_bias, relu,
                 rows,        y};
  detail::run_tasks(tasks, &forward_task, &job);
#else
  (void)g, (void)batch, (void)input, (void)input_pixel_major, (void)weights, (void)bias, (void)relu,
      (void)rows, (void)y, (void)scratch;
#endif
}

bool direct_weight_grad_supported(const ConvGeometry& g, bool input_pixel_major) {
#if defined(__AVX512F__)
  if (g.pad_h != 0 || g.pad_w != 0 || g.out_c > 16 * kMaxVectors) return false;
  if (input_pixel_major) return channel_chunk(g) != 0;
  return g.kernel_w >= 2 && g.kernel_w <= kMaxKernelW &&
         kTiles.fn[g.kernel_w][vectors(g)] != nullptr;
#else
  (void)g, (void)input_pixel_major;
  return false;
#endif
}

std::size_t conv_weight_grad_direct_scratch(const ConvGeometry& g, int batch,
                                            bool input_pixel_major) {
  if (!direct_weight_grad_supported(g, input_pixel_major)) return 0;
#if defined(__AVX512F__)
  const TapGroups taps = tap_groups(g, input_pixel_major);
  const int groups = weight_grad_groups(taps.run, vectors(g));
  const std::size_t tiles = static_cast<std::size_t>((taps.count + groups - 1) / groups);
  const std::size_t ldo = 16 * static_cast<std::size_t>(vectors(g));
  const std::size_t pixels = static_cast<std::size_t>(batch) * g.out_h() * g.out_w();
  return tiles * groups * taps.run * ldo + (pixels + 15) / 16 * 16;
#else
  (void)batch;
  return 0;
#endif
}

void conv_weight_grad_direct(const ConvGeometry& g, int batch, const float* input,
                             bool input_pixel_major, const float* dy_pm, float* dw,
                             float* scratch) {
  ALVINN_CHECK(direct_weight_grad_supported(g, input_pixel_major) && batch >= 1);
  ALVINN_CHECK(static_cast<double>(batch) * g.in_c * g.in_h * g.in_w <
               static_cast<double>(std::numeric_limits<int>::max()));
#if defined(__AVX512F__)
  const int oh = g.out_h(), ow = g.out_w();
  const int pixels = batch * oh * ow;
  const int v = vectors(g);
  const TapGroups taps = tap_groups(g, input_pixel_major);
  const int groups = weight_grad_groups(taps.run, v);
  const int tiles = (taps.count + groups - 1) / groups;
  const int ldo = v * 16;
  float* dwt = scratch;
  // The scratch's tail holds ints (written and read only as ints, within this call).
  int* pixel =
      reinterpret_cast<int*>(dwt + static_cast<std::size_t>(tiles) * groups * taps.run * ldo);
  const Strides in = input_strides(g, input_pixel_major);
  for (int s = 0, q = 0; s < batch; ++s) {
    for (int y = 0; y < oh; ++y) {
      for (int x = 0; x < ow; ++x) {
        pixel[q++] = s * in.sample + y * g.stride_h * in.row + x * g.stride_w * in.column;
      }
    }
  }
  // Two tasks when a worker is there and the product is big enough to pay for waking it.
  const double flops = 2.0 * pixels * g.col_rows() * g.out_c;
  const int tasks =
      std::clamp(flops >= detail::kParallelFlops ? std::min(num_threads(), tiles) : 1, 1, tiles);
  WeightGradJob job{&g,    taps, kTiles.fn[taps.run][v], groups, tiles, tasks, input, pixel, pixels,
                    dy_pm, dwt};
  detail::run_tasks(tasks, &weight_grad_task, &job);
  // dwt (group rows × channels) → dw (channels × taps).
  const int k = g.col_rows();
  for (int q = 0; q < taps.count; ++q) {
    for (int r = 0; r < taps.run; ++r) {
      const float* src = dwt + (static_cast<std::ptrdiff_t>(q) * taps.run + r) * ldo;
      const int t = taps.tap(q, r);
      for (int o = 0; o < g.out_c; ++o) dw[static_cast<std::ptrdiff_t>(o) * k + t] = src[o];
    }
  }
#else
  (void)g, (void)batch, (void)input, (void)input_pixel_major, (void)dy_pm, (void)dw, (void)scratch;
#endif
}

}  // namespace alvinn::nets
