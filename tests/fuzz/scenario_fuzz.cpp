// Fuzzes scenario files (drive/world/scenario.h) against a folder holding the built-in
// scenarios' network files, so that accepted scenarios are reachable: a rejected text must
// be an alvinn::Error; an accepted one must be written back (scenario_to_toml) as text that
// reads back to the same scenario. The "NAME[:lane=N]" choice syntax is fuzzed on the same
// input.
#include <fstream>
#include <string>

#include "drive/world/embedded_scenarios.h"
#include "drive/world/scenario.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// The built-in scenarios' files, written once: relative paths in inputs resolve here.
const std::string& base_dir() {
  static const std::string dir = [] {
    const auto d = alvinn::fuzz::scratch() / "scenarios";
    std::filesystem::create_directories(d);
    for (std::size_t i = 0; i < alvinn::drive::kEmbeddedScenarioFileCount; ++i) {
      const auto& f = alvinn::drive::kEmbeddedScenarioFiles[i];
      std::ofstream(d / f.path, std::ios::binary) << f.text;
    }
    return d.string();
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = alvinn::fuzz::as_text(data, size);
  const std::string file = base_dir() + "/fuzz.toml";
  alvinn::fuzz::one_input([&] {
    const alvinn::drive::Scenario s = alvinn::drive::parse_scenario(text, file, base_dir());
    alvinn::fuzz::round_trip([&] {
      const std::string written = alvinn::drive::scenario_to_toml(s);
      const auto again = alvinn::drive::parse_scenario(written, file, "/nonexistent");
      if (alvinn::drive::scenario_to_toml(again) != written || again.name != s.name)
        alvinn::fuzz::round_trip_failed(written);
    });
  });
  // The choice syntax never throws; a lane it accepts is a small number.
  const auto choice = alvinn::drive::parse_scenario_choice(std::string(text));
  if (choice.lane < -2 || choice.lane > 99) alvinn::fuzz::round_trip_failed("scenario choice lane");
  return 0;
}
