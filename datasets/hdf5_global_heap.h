// A check of an HDF5 file's global heap collections (where variable-length strings live) that
// runs before libhdf5 reads them. Debian 12's libhdf5 (1.10.8) walks a collection's objects
// by their stated sizes and never checks that a step moves forward: a free-space entry of
// size 0 makes it loop forever (found by the episode-file fuzzer), and a size past the end of
// the collection moves its cursor outside the buffer. Such a file is refused here instead.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace alvinn::datasets {

// The problem with the first collection in `bytes` (a whole HDF5 file) that libhdf5 would
// loop on or read outside of, or nothing. A collection is a "GCOL" signature of version 1
// whose stated size fits in the file; anything else there is left to libhdf5, which refuses it.
std::optional<std::string> global_heap_problem(std::string_view bytes);

// The same for the file at `path`, mapped rather than read. Throws alvinn::Error (naming
// the file) when it cannot be read; returns the problem otherwise.
std::optional<std::string> global_heap_problem_in_file(const std::string& path);

}  // namespace alvinn::datasets
