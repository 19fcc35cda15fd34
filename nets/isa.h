#pragma once
// The kernel backends of the nets core and which one a process uses.
//
// One binary carries every backend its platform can have: on x86-64 the hand-written AVX-512
// and AVX2+FMA kernels (each compiled with its own instruction-set flags, nets/avx512/ and
// nets/avx2/) and everywhere the portable one, Eigen's GEMM on the same im2col driver
// (nets/eigen/). The best backend this CPU runs is chosen once, at first use; the environment
// variable ALVINN_ISA=avx512|avx2|eigen forces one. Results are bit-for-bit reproducible for
// one backend and one thread count on one CPU model; different backends sum in different
// orders and give different last bits.

#include <string>
#include <vector>

namespace alvinn::nets {

// A kernel backend, by the instruction set its kernels are written for.
enum class Isa { kAvx512, kAvx2, kEigen };

// "avx512", "avx2", "eigen": the names ALVINN_ISA takes.
const char* isa_name(Isa isa);

// What a CPU (and its operating system) can run, as x86-64 micro-architecture levels:
// v3 = AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE; v4 = v3 + AVX-512 F, BW, CD, DQ, VL. The
// AVX2 backend needs v3, the AVX-512 backend v4 (they are compiled for exactly those sets).
struct CpuLevels {
  bool x86_64_v3 = false;
  bool x86_64_v4 = false;
};

// The levels of the CPU this process runs on (all false on other architectures).
CpuLevels cpu_levels();

// The backends this build has and a CPU of these levels runs, fastest first (Eigen last,
// always present).
std::vector<Isa> runnable_isas(const CpuLevels& cpu);

// The backend for a request: null or empty picks the fastest runnable one; otherwise the
// named backend. Throws alvinn::Error naming ALVINN_ISA for an unknown name or a backend this
// CPU cannot run (with what it can run), never lets such a backend's kernels run.
Isa choose_isa(const char* request, const CpuLevels& cpu);

// The backend of this process: choose_isa(getenv("ALVINN_ISA"), cpu_levels()), decided on
// the first call (thread-safe) and fixed afterwards. Throws as choose_isa does (and again on
// every call while ALVINN_ISA stays bad).
Isa active_isa();

// runnable_isas(cpu_levels()): the backends a caller may ask for explicitly (tests run on each).
std::vector<Isa> available_isas();

// "kernels: avx512; available: avx512 avx2 eigen", for --version and benchmark headers.
// Throws as active_isa does.
std::string kernels_summary();

}  // namespace alvinn::nets
