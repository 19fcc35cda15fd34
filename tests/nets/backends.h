#pragma once
// The kernel backends the nets tests run their cases on: every one this CPU can run
// (nets::available_isas; an AVX-512 machine tests all three), as a GoogleTest parameter
// named after the backend ("avx512", "avx2", "eigen").

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <tuple>
#include <vector>

#include "nets/isa.h"

namespace alvinn::nets {

// How GoogleTest prints a backend parameter (in test listings and CTest's names).
inline void PrintTo(Isa isa, std::ostream* os) { *os << isa_name(isa); }

}  // namespace alvinn::nets

namespace alvinn::nets::testing {

inline std::vector<Isa> test_isas() { return available_isas(); }

inline std::string isa_param_name(const ::testing::TestParamInfo<Isa>& info) {
  return isa_name(info.param);
}

// For suites parameterised over (backend, threads): "avx512_2".
inline std::string isa_threads_param_name(
    const ::testing::TestParamInfo<std::tuple<Isa, int>>& info) {
  return std::string(isa_name(std::get<0>(info.param))) + "_" +
         std::to_string(std::get<1>(info.param));
}

}  // namespace alvinn::nets::testing
