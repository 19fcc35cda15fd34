#include "nets/isa.h"

#include <cstdlib>
#include <cstring>

#include "common/error.h"

namespace alvinn::nets {
namespace {

// Set by nets/CMakeLists.txt when the x86 backends are compiled in (x86-64 builds).
#if defined(ALVINN_X86_BACKENDS)
constexpr bool kX86Backends = true;
#else
constexpr bool kX86Backends = false;
#endif

constexpr Isa kAll[] = {Isa::kAvx512, Isa::kAvx2, Isa::kEigen};

bool runs_on(Isa isa, const CpuLevels& cpu) {
  switch (isa) {
    case Isa::kAvx512:
      return kX86Backends && cpu.x86_64_v4;
    case Isa::kAvx2:
      return kX86Backends && cpu.x86_64_v3;
    case Isa::kEigen:
      return true;
  }
  return false;
}

std::string names(const std::vector<Isa>& isas) {
  std::string s;
  for (Isa isa : isas) s.append(s.empty() ? "" : " ").append(isa_name(isa));
  return s;
}

}  // namespace

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::kAvx512:
      return "avx512";
    case Isa::kAvx2:
      return "avx2";
    case Isa::kEigen:
      return "eigen";
  }
  return "?";
}

CpuLevels cpu_levels() {
  CpuLevels cpu;
#if defined(__x86_64__)
  // libgcc's checks include the operating system's support (XCR0) for the vector state.
  __builtin_cpu_init();
#if defined(__clang__)
  // Clang 14 knows no level names here (the fuzz build uses it): the features our kernels
  // are compiled for (nets/CMakeLists.txt), one by one. F16C, LZCNT and MOVBE it cannot
  // name; every CPU with AVX2 and BMI2 (Haswell, Excavator and later) has them.
  cpu.x86_64_v3 = __builtin_cpu_supports("avx") && __builtin_cpu_supports("avx2") &&
                  __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
                  __builtin_cpu_supports("bmi2") && __builtin_cpu_supports("popcnt") &&
                  __builtin_cpu_supports("sse4.2");
  cpu.x86_64_v4 = cpu.x86_64_v3 && __builtin_cpu_supports("avx512f") &&
                  __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512cd") &&
                  __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
  cpu.x86_64_v3 = __builtin_cpu_supports("x86-64-v3");
  cpu.x86_64_v4 = __builtin_cpu_supports("x86-64-v4");
#endif
#endif
  return cpu;
}

std::vector<Isa> runnable_isas(const CpuLevels& cpu) {
  std::vector<Isa> out;
  for (Isa isa : kAll) {
    if (runs_on(isa, cpu)) out.push_back(isa);
  }
  return out;
}

Isa choose_isa(const char* request, const CpuLevels& cpu) {
  const std::vector<Isa> runnable = runnable_isas(cpu);
  if (request == nullptr || request[0] == '\0') return runnable.front();
  for (Isa isa : kAll) {
    if (std::strcmp(request, isa_name(isa)) != 0) continue;
    if (runs_on(isa, cpu)) return isa;
    throw Error("ALVINN_ISA",
                std::string("this CPU cannot run the ") + isa_name(isa) + " kernels (" +
                    (isa == Isa::kAvx512 ? "they need x86-64-v4: AVX-512 F, BW, CD, DQ, VL"
                                         : "they need x86-64-v3: AVX2, FMA, BMI2") +
                    (kX86Backends ? "" : "; this build has no x86 kernels") +
                    "); it can run: " + names(runnable));
  }
  throw Error("ALVINN_ISA", std::string("unknown kernel backend '") + request +
                                "' (avx512, avx2 or eigen; this CPU can run: " + names(runnable) +
                                ")");
}

Isa active_isa() {
  // A function-local static: chosen once, on first use; an exception leaves it unset.
  static const Isa chosen = choose_isa(std::getenv("ALVINN_ISA"), cpu_levels());
  return chosen;
}

std::vector<Isa> available_isas() { return runnable_isas(cpu_levels()); }

std::string kernels_summary() {
  return std::string("kernels: ") + isa_name(active_isa()) +
         "; available: " + names(available_isas());
}

}  // namespace alvinn::nets
