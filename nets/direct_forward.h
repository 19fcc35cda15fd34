#pragma once
// Internal to the x86 backends: the direct convolution forward (nets/conv_direct.h), written
// once against a vector vocabulary `Simd` (nets/avx512/simd.h: 16 lanes, 32 registers;
// nets/avx2/simd.h: 8 lanes, 16 registers, so smaller tiles) and instantiated by each
// backend's conv_direct.cpp, compiled with that backend's flags. Internal linkage: each
// instantiation is its backend's own (nets/backend.h says why that matters).
//
// The vector lanes run over output channels: the transposed weights give each tap's out_c
// values as vectors, and the image values are broadcast straight from the input, a piece of
// consecutive output pixels of one row at a fixed step from one pointer.

#include <cstddef>
#include <utility>

#include "nets/backend.h"
#include "nets/backend_util.h"
#include "nets/compute.h"
#include "nets/gemm.h"

namespace alvinn::nets {
namespace {

// Floats between neighbours of the input along each axis, for NCHW or pixel-major (NHWC).
struct Strides {
  int sample, channel, row, column;
};
inline Strides input_strides(const ConvGeometry& g, bool pixel_major) {
  const int plane = g.in_h * g.in_w;
  if (pixel_major) return {plane * g.in_c, 1, g.in_w * g.in_c, g.in_c};
  return {plane * g.in_c, plane, g.in_w, 1};
}

// kTranspose: the backend's nets::transpose (the pixel-major rows → NCHW copy of y).
template <class Simd, auto kTranspose>
struct DirectForward {
  using Vec = typename Simd::Vec;
  using Mask = typename Simd::Mask;
  static constexpr int kLanes = Simd::kLanes;
  static constexpr int kMaxVectors = 64 / kLanes;  // out_c ≤ 64

  static int vectors(const ConvGeometry& g) { return (g.out_c + kLanes - 1) / kLanes; }

  // The lanes of the last vector of out_c channels that hold channels.
  static Mask last_lanes(int out_c) {
    const int rem = out_c % kLanes;
    return Simd::first(rem == 0 ? kLanes : rem);
  }

  // Output pixels per register tile row group ("piece": consecutive pixels of one output
  // row) for kV vectors of channels: kR·kV accumulators per piece, kV weight vectors and one
  // broadcast in flight.
  static constexpr int max_piece(int v) { return (Simd::kRegisters - v - 1) / v; }
  static constexpr int kMaxPiece = 8;
  static constexpr int forward_groups(int r, int v) {
    const int g = max_piece(v) / r;
    return g > 3 ? 3 : g;
  }

  // One register tile of the forward: kG pieces of kR output pixels, all channels, over one
  // block of taps: sum = Σ_kk base[g][tap[kk] + r·step] · wt[kk·ldw + o] (step = kSw, or the
  // argument when kSw is 0) from zero with the taps in order (wt: the transposed weights,
  // zero-padded to ldw = lanes·kV columns), then out[g][r·ldo + o] = sum (first block) or
  // sum + out, then + bias[o] on the last block, + 0, and the ReLU: the GEMM's store, so the
  // GEMM's bits (nets/gemm.h, gemm_k_block).
  template <int kSw, int kR, int kG, int kV>
  static void tile(const float* const* base, int step, const int* tap, int taps, const float* wt,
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
          for (int v = 0; v < kV; ++v) {
            acc[g * kR + r][v] = Simd::fmadd(x, w[v], acc[g * kR + r][v]);
          }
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

  using TileFn = void (*)(const float* const*, int, const int*, int, const float*, int,
                          const float*, bool, bool, bool, Mask, float* const*, int);

  template <int kSw, int kR, int kV>
  static constexpr TileFn tile_for() {
    if constexpr (kR > max_piece(kV) || forward_groups(kR, kV) < 1) {
      return nullptr;
    } else {
      return &tile<kSw, kR, forward_groups(kR, kV), kV>;
    }
  }

  // [column step: 0 = any, given at run time; 1, 2][piece][vectors]
  struct Table {
    TileFn fn[3][kMaxPiece + 1][kMaxVectors + 1];
  };

  template <int kSw, int... kR>
  static constexpr void fill(TileFn (&fn)[kMaxPiece + 1][kMaxVectors + 1],
                             std::integer_sequence<int, kR...>) {
    ((fn[kR + 1][1] = tile_for<kSw, kR + 1, 1>(), fn[kR + 1][2] = tile_for<kSw, kR + 1, 2>(),
      fn[kR + 1][3] = tile_for<kSw, kR + 1, 3>(), fn[kR + 1][4] = tile_for<kSw, kR + 1, 4>()),
     ...);
    if constexpr (kMaxVectors > 4) {
      ((fn[kR + 1][5] = tile_for<kSw, kR + 1, 5>(), fn[kR + 1][6] = tile_for<kSw, kR + 1, 6>(),
        fn[kR + 1][7] = tile_for<kSw, kR + 1, 7>(), fn[kR + 1][8] = tile_for<kSw, kR + 1, 8>()),
       ...);
    }
  }

  static constexpr Table make_table() {
    Table t{};
    fill<0>(t.fn[0], std::make_integer_sequence<int, kMaxPiece>{});
    fill<1>(t.fn[1], std::make_integer_sequence<int, kMaxPiece>{});
    fill<2>(t.fn[2], std::make_integer_sequence<int, kMaxPiece>{});
    return t;
  }

  static constexpr Table kTiles = make_table();

  // Piece length for output rows of ow pixels, ≤ ow and as long as the registers allow. A
  // row's last piece is shifted left to end at the row's end, recomputing a few pixels, so
  // the length that recomputes fewest wins (14 → 2 × 7, not 8 + 8), then the longer one.
  static int piece_length(const ConvGeometry& g) {
    const int ow = g.out_w();
    const int longest = imin(imin(ow, max_piece(vectors(g))), kMaxPiece);
    int best = longest;
    for (int r = longest; r >= 2; --r) {
      const int computed = (ow + r - 1) / r * r;
      if (computed < (ow + best - 1) / best * best) best = r;
    }
    return best;
  }

  struct Job {
    const ConvGeometry* g;
    TileFn tile;
    int piece;   // pixels per piece
    int groups;  // pieces per tile
    int batch;
    int tasks;
    const float* input;
    Strides in;  // the input's layout
    const int* tap;
    const float* wt;
    const float* bias;  // padded to lanes·vectors
    bool relu;
    float* rows;  // batch·P × out_c
    float* y;     // NCHW, or null: rows is the output
  };

  static void task(void* ctx, int t) {
    const Job& job = *static_cast<const Job*>(ctx);
    const ConvGeometry& g = *job.g;
    const int oh = g.out_h(), ow = g.out_w(), pixels = oh * ow;
    const int per_row = (ow + job.piece - 1) / job.piece;
    const int s0 = job.batch * t / job.tasks, s1 = job.batch * (t + 1) / job.tasks;
    const int pieces = (s1 - s0) * oh * per_row;
    const int ldw = vectors(g) * kLanes;
    const Mask last = last_lanes(g.out_c);
    // A row's last piece, shifted left to end at the row's end, and pieces past the last
    // one (which repeat the first) write to a group's own buffer: pieces never write the
    // same pixel, and the shifted piece's new pixels are copied out after its last k block.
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
        const int x = imin(nominal, ow - job.piece);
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
        const int kc = imin(k_block, k - p0);
        job.tile(base, g.stride_w * job.in.column, job.tap + p0, kc,
                 job.wt + static_cast<std::ptrdiff_t>(p0) * ldw, ldw, job.bias, job.relu, p0 == 0,
                 p0 + kc >= k, last, out, g.out_c);
      }
      for (int gi = 0; gi < 3; ++gi) {
        if (copy_to[gi] == nullptr) continue;
        copy_floats(copy_to[gi], own[gi] + static_cast<std::ptrdiff_t>(skip[gi]) * g.out_c,
                    static_cast<long>(job.piece - skip[gi]) * g.out_c);
      }
    }
    // Pixel-major rows → NCHW, per sample, while they are in cache.
    for (int s = s0; s < s1 && job.y != nullptr; ++s) {
      kTranspose(job.rows + static_cast<std::ptrdiff_t>(s) * pixels * g.out_c, g.out_c, pixels,
                 g.out_c, job.y + static_cast<std::ptrdiff_t>(s) * g.out_c * pixels, pixels,
                 nullptr);
    }
  }

  // The contract of the Backend entries direct_forward_supported, _scratch and direct_forward
  // (nets/backend.h, nets/conv_direct.h).
  static bool supported(const ConvGeometry& g) {
    return g.pad_h == 0 && g.pad_w == 0 && (g.stride_w == 1 || g.stride_w == 2) && g.out_w() >= 2 &&
           g.out_c <= kLanes * kMaxVectors &&
           kTiles.fn[g.stride_w][piece_length(g)][vectors(g)] != nullptr &&
           kTiles.fn[0][piece_length(g)][vectors(g)] != nullptr;
  }

  static std::size_t scratch(const ConvGeometry& g) {
    // Transposed weights and the padded bias ((K + 1) × lanes·vectors), then K tap offsets.
    const std::size_t k = static_cast<std::size_t>(g.col_rows());
    const std::size_t ldw = kLanes * static_cast<std::size_t>(vectors(g));
    return (k + 1) * ldw + (k + 15) / 16 * 16;
  }

  static void run(const Compute& cx, const ConvGeometry& g, int batch, const float* input,
                  bool input_pixel_major, const float* weights, const float* bias, bool relu,
                  float* rows, float* y, float* scratch) {
    ALVINN_BACKEND_CHECK(supported(g) && batch >= 1);
    const int k = g.col_rows();
    const int v = vectors(g);
    const int ldw = v * kLanes;
    // Weights transposed (taps × channels), zero-padded to whole vectors; the bias likewise.
    float* wt = scratch;
    for (int t = 0; t < k; ++t) {
      for (int o = g.out_c; o < ldw; ++o) wt[static_cast<std::ptrdiff_t>(t) * ldw + o] = 0.0f;
    }
    kTranspose(weights, k, g.out_c, k, wt, ldw, nullptr);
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
    const int tasks = iclamp(flops >= detail::kParallelFlops ? cx.threads() : 1, 1, batch);
    // NCHW input steps stride_w floats between a piece's pixels (a constant in the kernel);
    // pixel-major input stride_w·in_c.
    const int step_kind = input_pixel_major ? 0 : g.stride_w;
    Job job{&g,          kTiles.fn[step_kind][piece][v],
            piece,       forward_groups(piece, v),
            batch,       tasks,
            input,       in,
            tap,         wt,
            padded_bias, relu,
            rows,        y};
    cx.run_tasks(tasks, &task, &job);
  }
};

}  // namespace
}  // namespace alvinn::nets
