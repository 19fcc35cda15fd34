#include "nets/isa.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/error.h"
#include "nets/compute.h"

namespace alvinn::nets {
namespace {

constexpr CpuLevels kOld{};                 // baseline x86-64: no AVX2
constexpr CpuLevels kHaswell{true, false};  // AVX2 + FMA, no AVX-512
constexpr CpuLevels kZen5{true, true};      // AVX-512

// The message of choose_isa's error, or "" when it chose.
std::string error_of(const char* request, const CpuLevels& cpu) {
  try {
    choose_isa(request, cpu);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Without a request each CPU gets the fastest backend it runs; Eigen runs everywhere.
TEST(Isa, TheFastestRunnableBackendIsChosen) {
  EXPECT_EQ(choose_isa(nullptr, kOld), Isa::kEigen);
  EXPECT_EQ(choose_isa("", kOld), Isa::kEigen);
#if defined(__x86_64__)
  EXPECT_EQ(choose_isa(nullptr, kHaswell), Isa::kAvx2);
  EXPECT_EQ(choose_isa(nullptr, kZen5), Isa::kAvx512);
  EXPECT_EQ(runnable_isas(kZen5), (std::vector<Isa>{Isa::kAvx512, Isa::kAvx2, Isa::kEigen}));
  EXPECT_EQ(runnable_isas(kHaswell), (std::vector<Isa>{Isa::kAvx2, Isa::kEigen}));
#endif
  EXPECT_EQ(runnable_isas(kOld), std::vector<Isa>{Isa::kEigen});
}

TEST(Isa, AForcedBackendIsUsedWhereTheCpuRunsIt) {
  EXPECT_EQ(choose_isa("eigen", kOld), Isa::kEigen);
  EXPECT_EQ(choose_isa("eigen", kZen5), Isa::kEigen);
#if defined(__x86_64__)
  EXPECT_EQ(choose_isa("avx2", kZen5), Isa::kAvx2);
  EXPECT_EQ(choose_isa("avx2", kHaswell), Isa::kAvx2);
  EXPECT_EQ(choose_isa("avx512", kZen5), Isa::kAvx512);
#endif
}

// A backend the CPU lacks is an error that says so and what the CPU can run, never a
// SIGILL later; an unknown name lists the names.
TEST(Isa, AForcedBackendTheCpuLacksOrAnUnknownOneIsAClearError) {
  EXPECT_EQ(error_of("avx512", kHaswell),
            "ALVINN_ISA: this CPU cannot run the avx512 kernels (they need x86-64-v4: AVX-512 F, "
            "BW, CD, DQ, VL); it can run: avx2 eigen");
  EXPECT_NE(error_of("avx2", kOld).find("cannot run the avx2 kernels"), std::string::npos);
  EXPECT_NE(error_of("avx2", kOld).find("it can run: eigen"), std::string::npos);
  EXPECT_EQ(error_of("sse9", kHaswell),
            "ALVINN_ISA: unknown kernel backend 'sse9' (avx512, avx2 or eigen; this CPU can run: "
            "avx2 eigen)");
  EXPECT_NE(error_of("AVX2", kZen5).find("unknown kernel backend 'AVX2'"), std::string::npos);
}

// This machine: the chosen backend is one it runs, the summary names it, and a Compute for a
// backend it lacks is refused the same way.
TEST(Isa, TheActiveBackendIsAvailableHere) {
  const std::vector<Isa> here = available_isas();
  ASSERT_FALSE(here.empty());
  EXPECT_EQ(here.back(), Isa::kEigen);
  bool found = false;
  for (Isa isa : here) found = found || isa == active_isa();
  EXPECT_TRUE(found);
  const std::string summary = kernels_summary();
  EXPECT_EQ(summary.rfind(std::string("kernels: ") + isa_name(active_isa()) + "; available: ", 0),
            0u)
      << summary;
  for (Isa isa : {Isa::kAvx512, Isa::kAvx2}) {
    bool runs = false;
    for (Isa h : here) runs = runs || h == isa;
    if (!runs) {
      EXPECT_THROW(Compute{isa}, Error) << isa_name(isa);
    }
  }
}

}  // namespace
}  // namespace alvinn::nets
