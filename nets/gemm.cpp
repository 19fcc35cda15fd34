#include "nets/gemm.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <memory>

#include "common/error.h"
#include "nets/gemm_direct.h"
#include "nets/gemm_kernel.h"
#include "nets/gemm_threads.h"
#include "nets/tensor.h"

namespace alvinn::nets {
namespace {

using detail::kMr;
using detail::kNr;

// Cache blocking. A k block of one B panel (kKcMax × kNr floats = 48 KiB on AVX-512) stays
// in L1 while all A panels of a row block stream past it; an A block (kMcMax × kKcMax,
// ≤ 216 KiB) stays in L2; a B block (kKcMax × kNc) in L3. k and m are split into
// near-equal blocks (k = 600 → 2 × 300, not 384 + 216) so no block is a thin remainder.
constexpr int kKcMax = 384;
constexpr int kMcMax = 12 * kMr;
constexpr int kNc = 128 * kNr;
// B block (floats) when A is a single block: a quarter of a 1 MiB L2.
constexpr int kL2BlockFloats = 64 * 1024;

using detail::kParallelFlops;  // 2·m·n·k below which a product stays on the caller
// Each thread gets at least this many kNr-wide column panels.
constexpr int kMinPanelsPerThread = 4;

int ceil_div(int a, int b) { return (a + b - 1) / b; }

// 64-byte aligned float buffer that only grows (allocation happens on the first call of
// a new, larger size, never in steady state).
class PackBuffer {
 public:
  float* get(std::size_t floats) {
    if (floats > capacity_) {
      // A B block reaches megabytes: aligned_floats puts those on huge pages.
      data_.reset(aligned_floats(floats));
      capacity_ = floats;
    }
    return data_.get();
  }

 private:
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  std::unique_ptr<float[], Free> data_;
  std::size_t capacity_ = 0;
};

struct Problem {
  bool ta;
  bool tb;
  int m;
  int n;
  int k;
  float alpha;
  const float* a;
  std::ptrdiff_t lda;
  const float* b;
  std::ptrdiff_t ldb;
  float beta;
  float* c;
  std::ptrdiff_t ldc;
  Epilogue epilogue;
  const PanelSource* source = nullptr;  // B packed on the fly (then b is unused)
};

// The store of a whole product (beta, both biases, the ReLU), for the direct kernels.
inline detail::TileStore whole_store(const Problem& p) {
  detail::TileStore whole;
  whole.alpha = p.alpha;
  whole.beta = p.beta;
  whole.row_bias = p.epilogue.row_bias;
  whole.col_bias = p.epilogue.col_bias;
  whole.relu = p.epilogue.activation == Activation::kRelu;
  return whole;
}

// The direct (unpacked) kernels for thin shapes: computes columns [j_begin, j_end) and
// returns true when the shape is one of theirs. The kernel family is chosen from the shape
// alone (never from the column range), so every thread count computes each element with
// the same code and order. An implicit B exists only as panels: always packed.
bool direct_columns(const Problem& p, int j_begin, int j_end) {
  if constexpr (detail::kHaveDirectKernels) {
    if (p.source != nullptr) return false;
    const detail::TileStore whole = whole_store(p);
    // A·Bᵀ with few rows or columns: packing would be most of the work.
    if (!p.ta && p.tb && (p.m <= detail::kFewRows || p.n <= 16)) {
      detail::dot_columns(p.m, j_begin, j_end, p.k, p.a, p.lda, p.b, p.ldb, p.c, p.ldc, whole);
      return true;
    }
    if (!p.tb && (p.m <= detail::kFewRows || (p.n <= 16 && p.m < 12))) {
      detail::row_columns(p.m, j_begin, j_end, p.k, p.a, p.ta ? 1 : p.lda, p.ta ? p.lda : 1, p.b,
                          p.ldb, p.c, p.ldc, whole);
      return true;
    }
  } else if constexpr (detail::kHaveRowKernelOnly) {
    // One k block (the packed path's bits), few rows: a batch-1 dense layer's dX and dW.
    if (p.source == nullptr && !p.tb && p.m <= detail::kFewRows &&
        p.k <= std::min(detail::kRowKernelMaxK, kKcMax)) {
      detail::row_columns(p.m, j_begin, j_end, p.k, p.a, p.ta ? 1 : p.lda, p.ta ? p.lda : 1, p.b,
                          p.ldb, p.c, p.ldc, whole_store(p));
      return true;
    }
  }
  return false;
}

// Packs the B panels of columns [jc, jc+nc) × k rows [pc, pc+kc) into bp (one per kNr).
void pack_b_block(const Problem& p, int pc, int kc, int jc, int nc, float* bp) {
  for (int jr = 0; jr < nc; jr += kNr) {
    float* panel = bp + static_cast<std::ptrdiff_t>(jr / kNr) * kc * kNr;
    if (p.source != nullptr) {
      p.source->pack(p.source->ctx, pc, kc, jc + jr, std::min(kNr, nc - jr), panel);
    } else {
      detail::pack_b_panel(p.tb, p.b, p.ldb, pc, kc, jc + jr, std::min(kNr, nc - jr), panel);
    }
  }
}

// Runs the micro-kernel over rows [ic, ic+mc) × columns [jc, jc+nc) of C for k block pc
// (A panels in ap, B panels in bp).
void kernel_block(const Problem& p, int ic, int mc, int jc, int nc, int pc, int kc, const float* ap,
                  const float* bp, [[maybe_unused]] bool a_packed = true) {
  const bool first = pc == 0;
  const bool last = pc + kc >= p.k;
  const bool relu = p.epilogue.activation == Activation::kRelu;
  for (int jr = 0; jr < nc; jr += kNr) {
    const int j = jc + jr;
    const float* bpanel = bp + static_cast<std::ptrdiff_t>(jr / kNr) * kc * kNr;
    for (int ir = 0; ir < mc; ir += kMr) {
      const int i = ic + ir;
      detail::TileStore store;
      store.alpha = p.alpha;
      store.beta = first ? p.beta : 1.0f;
      if (last) {
        store.row_bias = p.epilogue.row_bias ? p.epilogue.row_bias + i : nullptr;
        store.col_bias = p.epilogue.col_bias ? p.epilogue.col_bias + j : nullptr;
        store.relu = relu;
      }
#if defined(__AVX512F__)
      if (!a_packed) {
        detail::micro_kernel_unpacked_a(kc, p.a + i * p.lda + pc, p.lda, bpanel,
                                        p.c + i * p.ldc + j, p.ldc, std::min(kMr, mc - ir),
                                        std::min(kNr, nc - jr), store);
        continue;
      }
#endif
      detail::micro_kernel(kc, ap + static_cast<std::ptrdiff_t>(ir / kMr) * kc * kMr, bpanel,
                           p.c + i * p.ldc + j, p.ldc, std::min(kMr, mc - ir),
                           std::min(kNr, nc - jr), store);
    }
  }
}

// Columns per B block when all of op(A)'s rows fit one A block: kL2BlockFloats of B.
int one_row_block_nc(int kc_step) {
  return std::clamp(kL2BlockFloats / (kc_step * kNr), 1, kNc / kNr) * kNr;
}

// All of op(A)'s rows fit one A block (every convolution here: m = out channels ≤ 144).
// Then A is packed once per k block, and B goes in blocks small enough to stay in L2
// between being packed and being read by the kernel (the general order below packs up to
// kNc columns of B first: 1.2–1.9 MB for the driving CNN's convolutions, which went out to
// L3 and came back). Each element of C still sums its k blocks in the same order, with
// the same operations: results are bit-for-bit those of the general order.
void compute_columns_one_row_block(const Problem& p, int j_begin, int j_end, int kc_step, float* ap,
                                   float* bp) {
  const int nc_step = one_row_block_nc(kc_step);
  // With at most two B panels each A panel is read once or twice: reading A in place
  // (op(A) = A only, AVX-512 builds) costs less than packing it.
#if defined(__AVX512F__)
  const bool a_packed = p.ta || j_end - j_begin > 2 * kNr;
#else
  const bool a_packed = true;
#endif
  for (int pc = 0; pc < p.k; pc += kc_step) {
    const int kc = std::min(kc_step, p.k - pc);
    for (int ir = 0; a_packed && ir < p.m; ir += kMr) {
      detail::pack_a_panel(p.ta, p.a, p.lda, ir, std::min(kMr, p.m - ir), pc, kc,
                           ap + static_cast<std::ptrdiff_t>(ir / kMr) * kc * kMr);
    }
    for (int jc = j_begin; jc < j_end; jc += nc_step) {
      const int nc = std::min(nc_step, j_end - jc);
      pack_b_block(p, pc, kc, jc, nc, bp);
      kernel_block(p, 0, p.m, jc, nc, pc, kc, ap, bp, a_packed);
    }
  }
}

// Computes columns [j_begin, j_end) of C: the whole GEMM restricted to those columns.
// Returns true when it has reported every row of C to epilogue.rows_done itself.
bool compute_columns(const Problem& p, int j_begin, int j_end) {
  if (direct_columns(p, j_begin, j_end)) return false;
  thread_local PackBuffer a_buffer;
  thread_local PackBuffer b_buffer;
  const int kc_step = gemm_k_block(p.k);
  const int mc_step = ceil_div(ceil_div(p.m, ceil_div(p.m, kMcMax)), kMr) * kMr;
  float* ap = a_buffer.get(static_cast<std::size_t>(kc_step) * mc_step);
  if (p.m <= mc_step) {
    float* bp = b_buffer.get(static_cast<std::size_t>(kc_step) * one_row_block_nc(kc_step));
    compute_columns_one_row_block(p, j_begin, j_end, kc_step, ap, bp);
    return false;
  }
  float* bp = b_buffer.get(static_cast<std::size_t>(kc_step) * kNc);
  // One column block and one k block over all of C: each row block is final right after
  // its kernels run.
  const bool report_blocks = p.epilogue.rows_done != nullptr && j_begin == 0 && j_end == p.n &&
                             p.n <= kNc && p.k <= kc_step;
  for (int jc = j_begin; jc < j_end; jc += kNc) {
    const int nc = std::min(kNc, j_end - jc);
    for (int pc = 0; pc < p.k; pc += kc_step) {
      const int kc = std::min(kc_step, p.k - pc);
      pack_b_block(p, pc, kc, jc, nc, bp);
      for (int ic = 0; ic < p.m; ic += mc_step) {
        const int mc = std::min(mc_step, p.m - ic);
        for (int ir = 0; ir < mc; ir += kMr) {
          detail::pack_a_panel(p.ta, p.a, p.lda, ic + ir, std::min(kMr, mc - ir), pc, kc,
                               ap + static_cast<std::ptrdiff_t>(ir / kMr) * kc * kMr);
        }
        kernel_block(p, ic, mc, jc, nc, pc, kc, ap, bp);
        if (report_blocks) p.epilogue.rows_done(p.epilogue.rows_done_ctx, ic, ic + mc);
      }
    }
  }
  return report_blocks;
}

// k == 0 or alpha == 0: op(A)·op(B) contributes nothing and A, B are not read (BLAS rule).
void scale_only(const Problem& p) {
  const bool relu = p.epilogue.activation == Activation::kRelu;
  for (int i = 0; i < p.m; ++i) {
    float* ci = p.c + i * p.ldc;
    for (int j = 0; j < p.n; ++j) {
      float x = p.beta == 0.0f ? 0.0f : p.beta * ci[j];
      if (p.epilogue.row_bias != nullptr) x += p.epilogue.row_bias[i];
      if (p.epilogue.col_bias != nullptr) x += p.epilogue.col_bias[j];
      if (relu) x = std::max(x, 0.0f);
      ci[j] = x;
    }
  }
}

struct Split {
  const Problem* problem;
  int panels;
  int tasks;
};

void run_task(void* ctx, int t) {
  const Split& s = *static_cast<const Split*>(ctx);
  const int first = s.panels * t / s.tasks;
  const int end = s.panels * (t + 1) / s.tasks;
  compute_columns(*s.problem, first * kNr, std::min(s.problem->n, end * kNr));
}

int g_threads = 1;
std::unique_ptr<detail::WorkerPool> g_pool;

void run(const Problem& p) {
  const int m = p.m, n = p.n, k = p.k;
  if (k == 0 || p.alpha == 0.0f) {
    scale_only(p);
    if (p.epilogue.rows_done != nullptr) p.epilogue.rows_done(p.epilogue.rows_done_ctx, 0, m);
    return;
  }
  const int panels = ceil_div(n, kNr);
  int tasks = 1;
  if (g_pool != nullptr && 2.0 * m * n * k >= kParallelFlops) {
    tasks = std::clamp(panels / kMinPanelsPerThread, 1, g_pool->size());
  }
  Split split{&p, panels, tasks};
  bool reported = false;
  if (!(tasks > 1 && g_pool->try_run(tasks, run_task, &split))) reported = compute_columns(p, 0, n);
  if (!reported && p.epilogue.rows_done != nullptr) {
    p.epilogue.rows_done(p.epilogue.rows_done_ctx, 0, m);
  }
}

}  // namespace

void gemm(Trans trans_a, Trans trans_b, int m, int n, int k, float alpha, const float* a, int lda,
          const float* b, int ldb, float beta, float* c, int ldc, const Epilogue& epilogue) {
  ALVINN_CHECK(m >= 0 && n >= 0 && k >= 0);
  if (m == 0 || n == 0) {
    if (m > 0 && epilogue.rows_done != nullptr) epilogue.rows_done(epilogue.rows_done_ctx, 0, m);
    return;
  }
  const bool ta = trans_a == Trans::kYes;
  const bool tb = trans_b == Trans::kYes;
  ALVINN_CHECK(ldc >= n && lda >= (ta ? m : k) && ldb >= (tb ? k : n));
  run(Problem{ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, epilogue});
}

void gemm(Trans trans_a, int m, int n, int k, float alpha, const float* a, int lda,
          const PanelSource& b, float beta, float* c, int ldc, const Epilogue& epilogue) {
  ALVINN_CHECK(m >= 0 && n >= 0 && k >= 0 && b.pack != nullptr);
  if (m == 0 || n == 0) {
    if (m > 0 && epilogue.rows_done != nullptr) epilogue.rows_done(epilogue.rows_done_ctx, 0, m);
    return;
  }
  const bool ta = trans_a == Trans::kYes;
  ALVINN_CHECK(ldc >= n && lda >= (ta ? m : k));
  run(Problem{ta, false, m, n, k, alpha, a, lda, nullptr, 0, beta, c, ldc, epilogue, &b});
}

int gemm_panel_width() { return kNr; }

int gemm_k_block(int k) { return k <= 0 ? 1 : ceil_div(k, ceil_div(k, kKcMax)); }

void detail::run_tasks(int tasks, void (*fn)(void*, int), void* ctx) {
  if (tasks > 1 && g_pool != nullptr && tasks <= g_pool->size() &&
      g_pool->try_run(tasks, fn, ctx)) {
    return;
  }
  for (int t = 0; t < tasks; ++t) fn(ctx, t);
}

void gemm(Trans trans_a, Trans trans_b, int m, int n, int k, float alpha, const float* a, int lda,
          const float* b, int ldb, float beta, float* c, int ldc) {
  gemm(trans_a, trans_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, Epilogue{});
}

void set_num_threads(int threads) {
  ALVINN_CHECK(threads >= 1);
  if (threads == g_threads) return;
  g_pool.reset();
  if (threads > 1) g_pool = std::make_unique<detail::WorkerPool>(threads);
  g_threads = threads;
}

int num_threads() { return g_threads; }

}  // namespace alvinn::nets
