#pragma once
// The alvinn executable that the command tests run: this build's tools/alvinn, or the one
// named by $ALVINN_TEST_BINARY, so that the same tests can be run against another build (to
// see a regression test fail on the program from before its fix).

#include <cstdlib>
#include <string>

namespace alvinn::testing {

inline std::string alvinn_binary() {
  const char* other = std::getenv("ALVINN_TEST_BINARY");
  return other && *other ? std::string(other) : std::string(ALVINN_BINARY_DIR) + "/tools/alvinn";
}

}  // namespace alvinn::testing
