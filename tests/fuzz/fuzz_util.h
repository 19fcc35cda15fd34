#pragma once
// What every harness shares (tests/fuzz/*_fuzz.cpp): the rule that a rejected input is an
// alvinn::Error and nothing else, a scratch folder for readers that take a path, and the
// round-trip check of accepted inputs. Anything that escapes these — another exception
// type, a crash, a sanitizer report, an abort — is a finding.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "common/error.h"

namespace alvinn::fuzz {

// Runs `read` on one input: returning normally means accepted (the harness checked the
// round trip inside), alvinn::Error means rejected; any other exception aborts.
template <class F>
void one_input(F&& read) {
  try {
    read();
  } catch (const Error&) {
    // Rejected with a message: what the readers promise.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FINDING: an exception that is not alvinn::Error: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "FINDING: a non-standard exception\n");
    std::abort();
  }
}

// Runs the round trip of an accepted input: here every exception is a finding too (what
// was accepted and written back must be accepted again).
template <class F>
void round_trip(F&& write_and_read_back) {
  try {
    write_and_read_back();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FINDING: the round trip of an accepted input failed: %s\n", e.what());
    std::abort();
  }
}

// A round trip that did not give the same value back: a finding.
[[noreturn]] inline void round_trip_failed(const std::string& what) {
  std::fprintf(stderr, "FINDING: round trip differs: %s\n", what.c_str());
  std::abort();
}

// A private folder for the harness's files (in /dev/shm when there is one: no disk I/O per
// input), removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? std::filesystem::path("/dev/shm")
                                           : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("alvinn-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(scratch(), ignored);
    });
    return d;
  }();
  return dir;
}

// Writes the input's bytes to scratch()/name and returns its path.
inline std::filesystem::path input_file(const std::string& name, const std::uint8_t* data,
                                        std::size_t size) {
  const std::filesystem::path p = scratch() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace alvinn::fuzz
