#pragma once
// The built-in scenario files (TOML + plain node/edge XML from drive/scenarios/), compiled
// into the program by a CMake-generated source (drive/world/embed_files.cmake) so that they work
// from any build folder and any working directory.

#include <cstddef>

namespace alvinn::drive {

// One embedded file: its name (no folders) and its full text.
struct EmbeddedFile {
  const char* path;
  const char* text;
};

extern const EmbeddedFile kEmbeddedScenarioFiles[];
extern const std::size_t kEmbeddedScenarioFileCount;

}  // namespace alvinn::drive
