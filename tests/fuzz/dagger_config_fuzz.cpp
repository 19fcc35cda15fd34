// Fuzzes the DAgger experiment config (drive/dagger/dagger_config.h): a rejected text must be
// an alvinn::Error; an accepted one must be written back (dagger_config_to_toml) as text that
// reads back to the same config.
#include <string>

#include "drive/dagger/dagger_config.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  alvinn::fuzz::one_input([&] {
    const auto c =
        alvinn::drive::parse_dagger_config(alvinn::fuzz::as_text(data, size), "fuzz.toml");
    alvinn::fuzz::round_trip([&] {
      const std::string text = alvinn::drive::dagger_config_to_toml(c);
      const auto again = alvinn::drive::parse_dagger_config(text, "round-trip.toml");
      if (alvinn::drive::dagger_config_to_toml(again) != text) {
        alvinn::fuzz::round_trip_failed(text);
      }
    });
  });
  return 0;
}
