// Fuzzes benchmark suite files (drive/suites/suite.h): a rejected text must be an
// alvinn::Error; an accepted suite's canonical JSON must parse back to the same suite (the
// same canonical text, so the same hash).
#include <string>

#include "drive/suites/suite.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  alvinn::fuzz::one_input([&] {
    const auto s = alvinn::drive::parse_suite(alvinn::fuzz::as_text(data, size), "fuzz.json");
    alvinn::fuzz::round_trip([&] {
      const std::string text = alvinn::drive::suite_canonical_json(s);
      const auto again = alvinn::drive::parse_suite(text, "round-trip.json");
      if (alvinn::drive::suite_canonical_json(again) != text) alvinn::fuzz::round_trip_failed(text);
    });
  });
  return 0;
}
