// The AVX-512 direct convolutions (nets/conv_direct.h): the forward of nets/direct_forward.h
// at 16 lanes and 32 registers, and the weight gradient, whose register tile is a run of
// consecutive input floats (a kernel row on NCHW input, a run of channels on pixel-major
// input) × all output channels.

#include <climits>
#include <utility>

#include "nets/avx512/kernels.h"
#include "nets/avx512/simd.h"
#include "nets/direct_forward.h"

namespace alvinn::nets::avx512 {
namespace {

using Forward = DirectForward<Simd, &transpose>;
constexpr int kMaxVectors = Forward::kMaxVectors;

int vectors(const ConvGeometry& g) { return Forward::vectors(g); }
__mmask16 last_lanes(int out_c) { return Forward::last_lanes(out_c); }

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
  for (int r = imin(kMaxKernelW, g.in_c); r >= 2; --r) {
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
    const int count = imin(block, job.pixels - p0);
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

}  // namespace

bool direct_forward_supported(const ConvGeometry& g) { return Forward::supported(g); }

std::size_t direct_forward_scratch(const ConvGeometry& g) { return Forward::scratch(g); }

void direct_forward(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                    bool input_pixel_major, const float* weights, const float* bias, bool relu,
                    float* rows, float* y, float* scratch) {
  Forward::run(cx, g, batch, input, input_pixel_major, weights, bias, relu, rows, y, scratch);
}

bool direct_weight_grad_supported(const ConvGeometry& g, bool input_pixel_major) {
  if (g.pad_h != 0 || g.pad_w != 0 || g.out_c > 16 * kMaxVectors) return false;
  if (input_pixel_major) return channel_chunk(g) != 0;
  return g.kernel_w >= 2 && g.kernel_w <= kMaxKernelW &&
         kTiles.fn[g.kernel_w][vectors(g)] != nullptr;
}

std::size_t direct_weight_grad_scratch(const ConvGeometry& g, int batch, bool input_pixel_major) {
  const TapGroups taps = tap_groups(g, input_pixel_major);
  const int groups = weight_grad_groups(taps.run, vectors(g));
  const std::size_t tiles = static_cast<std::size_t>((taps.count + groups - 1) / groups);
  const std::size_t ldo = 16 * static_cast<std::size_t>(vectors(g));
  const std::size_t pixels = static_cast<std::size_t>(batch) * g.out_h() * g.out_w();
  return tiles * groups * taps.run * ldo + (pixels + 15) / 16 * 16;
}

void direct_weight_grad(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                        bool input_pixel_major, const float* dy_pm, float* dw, float* scratch) {
  ALVINN_BACKEND_CHECK(direct_weight_grad_supported(g, input_pixel_major) && batch >= 1);
  ALVINN_BACKEND_CHECK(static_cast<double>(batch) * g.in_c * g.in_h * g.in_w <
                       static_cast<double>(INT_MAX));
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
      iclamp(flops >= detail::kParallelFlops ? imin(cx.threads(), tiles) : 1, 1, tiles);
  WeightGradJob job{&g,    taps, kTiles.fn[taps.run][v], groups, tiles, tasks, input, pixel, pixels,
                    dy_pm, dwt};
  cx.run_tasks(tasks, &weight_grad_task, &job);
  // dwt (group rows × channels) → dw (channels × taps).
  const int k = g.col_rows();
  for (int q = 0; q < taps.count; ++q) {
    for (int r = 0; r < taps.run; ++r) {
      const float* src = dwt + (static_cast<std::ptrdiff_t>(q) * taps.run + r) * ldo;
      const int t = taps.tap(q, r);
      for (int o = 0; o < g.out_c; ++o) dw[static_cast<std::ptrdiff_t>(o) * k + t] = src[o];
    }
  }
}

}  // namespace alvinn::nets::avx512
