#include "nets/gemm.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <memory>

#include "common/error.h"
#include "nets/backend.h"
#include "nets/tensor.h"
#include "nets/thread_pool.h"

namespace alvinn::nets {
namespace {

using detail::Backend;
using detail::kParallelFlops;  // 2·m·n·k below which a product stays on the caller
using detail::StoredProduct;
using detail::TileStore;

// Cache blocking, in the backend's tile (mr × nr). A k block of one B panel (kKcMax × nr
// floats = 48 KiB on AVX-512) stays in L1 while all A panels of a row block stream past it;
// an A block (kMcPanels·mr × kKcMax, ≤ 216 KiB) stays in L2; a B block (kKcMax ×
// kNcPanels·nr) in L3. k and m are split into near-equal blocks (k = 600 → 2 × 300, not
// 384 + 216) so no block is a thin remainder.
constexpr int kKcMax = 384;
constexpr int kMcPanels = 12;
constexpr int kNcPanels = 128;
// B block (floats) when A is a single block: a quarter of a 1 MiB L2.
constexpr int kL2BlockFloats = 64 * 1024;
// Each thread gets at least this many nr-wide column panels.
constexpr int kMinPanelsPerThread = 4;
// A backend without a packed path (Eigen) gets big products in column blocks of about this
// many columns, fixed by the shape, so that any thread count computes the same blocks.
constexpr int kProductColumns = 512;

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
  const Backend* be;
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

// The store of a whole product (beta, both biases, the ReLU).
TileStore whole_store(const Problem& p) {
  return TileStore{p.alpha, p.beta, p.epilogue.row_bias, p.epilogue.col_bias,
                   p.epilogue.activation == Activation::kRelu};
}

StoredProduct stored(const Problem& p) {
  return StoredProduct{p.ta,  p.tb, p.m,   p.n, p.k,   p.a,
                       p.lda, p.b,  p.ldb, p.c, p.ldc, whole_store(p)};
}

// The backend's in-place kernels for thin shapes: computes columns [j_begin, j_end) and
// returns true when the shape is one of theirs (chosen from the shape alone, so every
// thread count computes each element with the same code and order). An implicit B exists
// only as panels: always packed.
bool direct_columns(const Problem& p, int j_begin, int j_end) {
  if (p.source != nullptr || p.be->direct_columns == nullptr) return false;
  return p.be->direct_columns(stored(p), j_begin, j_end);
}

// Packs the B panels of columns [jc, jc+nc) × k rows [pc, pc+kc) into bp (one per nr).
void pack_b_block(const Problem& p, int pc, int kc, int jc, int nc, float* bp) {
  const int nr = p.be->nr;
  // Panels follow each other (kc·nr floats apart): running pointers, no division per panel
  // (mr and nr come from the table at run time).
  float* panel = bp;
  for (int jr = 0; jr < nc; jr += nr, panel += static_cast<std::ptrdiff_t>(kc) * nr) {
    if (p.source != nullptr) {
      p.source->pack(p.source->ctx, pc, kc, jc + jr, std::min(nr, nc - jr), nr, panel);
    } else {
      p.be->pack_b(p.tb, p.b, p.ldb, pc, kc, jc + jr, std::min(nr, nc - jr), panel);
    }
  }
}

// Runs the micro-kernel over rows [ic, ic+mc) × columns [jc, jc+nc) of C for k block pc
// (A panels in ap, B panels in bp).
void kernel_block(const Problem& p, int ic, int mc, int jc, int nc, int pc, int kc, const float* ap,
                  const float* bp, bool a_packed = true) {
  const Backend& be = *p.be;
  const int mr = be.mr, nr = be.nr;
  const bool first = pc == 0;
  const bool last = pc + kc >= p.k;
  const bool relu = p.epilogue.activation == Activation::kRelu;
  const std::ptrdiff_t a_panel = static_cast<std::ptrdiff_t>(kc) * mr;
  const float* bpanel = bp;
  for (int jr = 0; jr < nc; jr += nr, bpanel += static_cast<std::ptrdiff_t>(kc) * nr) {
    const int j = jc + jr;
    const float* apanel = ap;
    for (int ir = 0; ir < mc; ir += mr, apanel += a_panel) {
      const int i = ic + ir;
      TileStore store{p.alpha, first ? p.beta : 1.0f, nullptr, nullptr, false};
      if (last) {
        store.row_bias = p.epilogue.row_bias ? p.epilogue.row_bias + i : nullptr;
        store.col_bias = p.epilogue.col_bias ? p.epilogue.col_bias + j : nullptr;
        store.relu = relu;
      }
      if (!a_packed) {
        be.micro_kernel_in_place_a(kc, p.a + i * p.lda + pc, p.lda, bpanel, p.c + i * p.ldc + j,
                                   p.ldc, std::min(mr, mc - ir), std::min(nr, nc - jr), store);
        continue;
      }
      be.micro_kernel(kc, apanel, bpanel, p.c + i * p.ldc + j, p.ldc, std::min(mr, mc - ir),
                      std::min(nr, nc - jr), store);
    }
  }
}

// Columns per B block when all of op(A)'s rows fit one A block: kL2BlockFloats of B.
int one_row_block_nc(int kc_step, int nr) {
  return std::clamp(kL2BlockFloats / (kc_step * nr), 1, kNcPanels) * nr;
}

// All of op(A)'s rows fit one A block (every convolution here: m = out channels ≤ 144).
// Then A is packed once per k block, and B goes in blocks small enough to stay in L2
// between being packed and being read by the kernel (the general order below packs up to
// kNc columns of B first: 1.2–1.9 MB for the driving CNN's convolutions, which went out to
// L3 and came back). Each element of C still sums its k blocks in the same order, with
// the same operations: results are bit-for-bit those of the general order.
void compute_columns_one_row_block(const Problem& p, int j_begin, int j_end, int kc_step, float* ap,
                                   float* bp) {
  const int mr = p.be->mr, nr = p.be->nr;
  const int nc_step = one_row_block_nc(kc_step, nr);
  // With at most two B panels each A panel is read once or twice: reading A in place
  // (op(A) = A only, backends with such a kernel) costs less than packing it.
  const bool a_packed =
      p.be->micro_kernel_in_place_a == nullptr || p.ta || j_end - j_begin > 2 * nr;
  for (int pc = 0; pc < p.k; pc += kc_step) {
    const int kc = std::min(kc_step, p.k - pc);
    float* apanel = ap;
    for (int ir = 0; a_packed && ir < p.m;
         ir += mr, apanel += static_cast<std::ptrdiff_t>(kc) * mr) {
      p.be->pack_a(p.ta, p.a, p.lda, ir, std::min(mr, p.m - ir), pc, kc, apanel);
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
  const int mr = p.be->mr, nr = p.be->nr;
  const int kc_step = gemm_k_block(p.k);
  const int mc_step = ceil_div(ceil_div(p.m, ceil_div(p.m, kMcPanels * mr)), mr) * mr;
  const int kNc = kNcPanels * nr;
  float* ap = a_buffer.get(static_cast<std::size_t>(kc_step) * mc_step);
  if (p.m <= mc_step) {
    float* bp = b_buffer.get(static_cast<std::size_t>(kc_step) * one_row_block_nc(kc_step, nr));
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
        float* apanel = ap;
        for (int ir = 0; ir < mc; ir += mr, apanel += static_cast<std::ptrdiff_t>(kc) * mr) {
          p.be->pack_a(p.ta, p.a, p.lda, ic + ir, std::min(mr, mc - ir), pc, kc, apanel);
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

// Columns [j_begin, j_end) on a backend without a packed path: its product on stored
// operands; an implicit B is first gathered (in nr-wide panels) into a k × columns matrix.
void product_columns(const Problem& p, int j_begin, int j_end) {
  if (p.source == nullptr) {
    p.be->product(stored(p), j_begin, j_end);
    return;
  }
  thread_local PackBuffer b_buffer;
  thread_local PackBuffer panel_buffer;
  const int nr = p.be->nr, w = j_end - j_begin;
  float* b = b_buffer.get(static_cast<std::size_t>(p.k) * w);
  float* panel = panel_buffer.get(static_cast<std::size_t>(p.k) * nr);
  for (int j = j_begin; j < j_end; j += nr) {
    const int cols = std::min(nr, j_end - j);
    p.source->pack(p.source->ctx, 0, p.k, j, cols, nr, panel);
    for (int kk = 0; kk < p.k; ++kk) {
      std::copy_n(panel + static_cast<std::ptrdiff_t>(kk) * nr, cols,
                  b + static_cast<std::ptrdiff_t>(kk) * w + (j - j_begin));
    }
  }
  StoredProduct block{p.ta, false, p.m,           w,     p.k,           p.a, p.lda,
                      b,    w,     p.c + j_begin, p.ldc, whole_store(p)};
  if (block.whole.col_bias != nullptr) block.whole.col_bias += j_begin;
  p.be->product(block, 0, w);
}

// One task's share of a split product: a contiguous range of `units` (nr-wide panels on the
// packed path, column blocks of `unit_columns` for a product backend).
struct Split {
  const Problem* problem;
  int units;
  int unit_columns;
  int tasks;
};

void run_task(void* ctx, int t) {
  const Split& s = *static_cast<const Split*>(ctx);
  const int first = s.units * t / s.tasks;
  const int end = s.units * (t + 1) / s.tasks;
  const int j_begin = first * s.unit_columns;
  const int j_end = std::min(s.problem->n, end * s.unit_columns);
  if (s.problem->be->product != nullptr) {
    // Each column block is one product, whichever task computes it.
    for (int j = j_begin; j < j_end; j += s.unit_columns) {
      product_columns(*s.problem, j, std::min(j_end, j + s.unit_columns));
    }
    return;
  }
  compute_columns(*s.problem, j_begin, j_end);
}

void run(const Compute& cx, const Problem& p) {
  const int m = p.m, n = p.n, k = p.k;
  if (k == 0 || p.alpha == 0.0f) {
    scale_only(p);
    if (p.epilogue.rows_done != nullptr) p.epilogue.rows_done(p.epilogue.rows_done_ctx, 0, m);
    return;
  }
  const bool big = 2.0 * m * n * k >= kParallelFlops;
  ThreadPool* pool = cx.pool();
  const int threads = pool == nullptr ? 1 : pool->size();
  Split split{&p, 0, 0, 1};
  if (p.be->product != nullptr) {
    // Column blocks fixed by the shape (one for a small product).
    split.units = big ? ceil_div(n, kProductColumns) : 1;
    split.unit_columns = ceil_div(n, split.units);
  } else {
    split.unit_columns = p.be->nr;
    split.units = ceil_div(n, split.unit_columns);
  }
  if (threads > 1 && big) {
    const int per_task = p.be->product != nullptr ? 1 : kMinPanelsPerThread;
    split.tasks = std::clamp(split.units / per_task, 1, threads);
  }
  bool reported = false;
  if (!(split.tasks > 1 && pool->try_run(split.tasks, run_task, &split))) {
    if (p.be->product != nullptr) {
      split.tasks = 1;
      run_task(&split, 0);
    } else {
      reported = compute_columns(p, 0, n);
    }
  }
  if (!reported && p.epilogue.rows_done != nullptr) {
    p.epilogue.rows_done(p.epilogue.rows_done_ctx, 0, m);
  }
}

}  // namespace

void gemm(const Compute& cx, Trans trans_a, Trans trans_b, int m, int n, int k, float alpha,
          const float* a, int lda, const float* b, int ldb, float beta, float* c, int ldc,
          const Epilogue& epilogue) {
  ALVINN_CHECK(m >= 0 && n >= 0 && k >= 0);
  if (m == 0 || n == 0) {
    if (m > 0 && epilogue.rows_done != nullptr) epilogue.rows_done(epilogue.rows_done_ctx, 0, m);
    return;
  }
  const bool ta = trans_a == Trans::kYes;
  const bool tb = trans_b == Trans::kYes;
  ALVINN_CHECK(ldc >= n && lda >= (ta ? m : k) && ldb >= (tb ? k : n));
  run(cx, Problem{&cx.backend(), ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, epilogue});
}

void gemm(const Compute& cx, Trans trans_a, int m, int n, int k, float alpha, const float* a,
          int lda, const PanelSource& b, float beta, float* c, int ldc, const Epilogue& epilogue) {
  ALVINN_CHECK(m >= 0 && n >= 0 && k >= 0 && b.pack != nullptr);
  if (m == 0 || n == 0) {
    if (m > 0 && epilogue.rows_done != nullptr) epilogue.rows_done(epilogue.rows_done_ctx, 0, m);
    return;
  }
  const bool ta = trans_a == Trans::kYes;
  ALVINN_CHECK(ldc >= n && lda >= (ta ? m : k));
  run(cx, Problem{&cx.backend(), ta, false, m, n, k, alpha, a, lda, nullptr, 0, beta, c, ldc,
                  epilogue, &b});
}

void gemm(const Compute& cx, Trans trans_a, Trans trans_b, int m, int n, int k, float alpha,
          const float* a, int lda, const float* b, int ldb, float beta, float* c, int ldc) {
  gemm(cx, trans_a, trans_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, Epilogue{});
}

int gemm_panel_width(const Compute& cx) { return cx.backend().nr; }

int gemm_k_block(int k) { return k <= 0 ? 1 : ceil_div(k, ceil_div(k, kKcMax)); }

}  // namespace alvinn::nets
