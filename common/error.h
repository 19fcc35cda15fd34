#pragma once
// Errors of the three kinds described in ../shared/STYLE.md:
// - broken invariants (bugs): ALVINN_CHECK, which reports file and line and aborts, in
//   release builds too;
// - bad input or environment: throw alvinn::Error naming the file and the problem;
// - expected events (lane departure, end of episode): return values, never exceptions.

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace alvinn {

// Bad input or environment: a missing or corrupt file, a bad config, no GL context.
// The message names the file (when there is one) and the problem; main prints it and
// exits non-zero.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  // "FILE: PROBLEM", the house form for errors about a file.
  Error(const std::string& file, const std::string& problem)
      : std::runtime_error(file + ": " + problem) {}
};

namespace detail {
[[noreturn]] inline void check_failed(const char* expr, const char* file, int line,
                                      const char* msg) {
  std::fprintf(stderr, "alvinn: internal error: %s:%d: check failed: %s%s%s\n", file, line,
               expr, msg[0] ? ": " : "", msg);
  std::fflush(stderr);
  std::abort();
}
}  // namespace detail

}  // namespace alvinn

// Aborts with file and line when an invariant is broken. Not for input validation.
#define ALVINN_CHECK(cond)                                                \
  do {                                                                    \
    if (!(cond)) ::alvinn::detail::check_failed(#cond, __FILE__, __LINE__, ""); \
  } while (0)
#define ALVINN_CHECK_MSG(cond, msg)                                        \
  do {                                                                     \
    if (!(cond)) ::alvinn::detail::check_failed(#cond, __FILE__, __LINE__, msg); \
  } while (0)
