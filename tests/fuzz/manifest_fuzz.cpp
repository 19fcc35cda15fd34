// Fuzzes dataset manifests (datasets/manifest.h) as read from a folder: a rejected manifest
// must be an alvinn::Error; an accepted one must be written back and read to the same
// entries.
#include "datasets/manifest.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path in = alvinn::fuzz::scratch() / "in", out = alvinn::fuzz::scratch() / "out";
  static const bool made = fs::create_directories(in) && fs::create_directories(out);
  (void)made;
  alvinn::fuzz::one_input([&] {
    alvinn::fuzz::input_file("in/manifest.json", data, size);
    const auto m = alvinn::datasets::read_manifest(in);
    alvinn::fuzz::round_trip([&] {
      alvinn::datasets::write_manifest(out, m);
      const auto again = alvinn::datasets::read_manifest(out);
      if (again.episodes != m.episodes) alvinn::fuzz::round_trip_failed("manifest entries");
    });
  });
  return 0;
}
