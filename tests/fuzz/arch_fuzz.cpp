// Fuzzes architecture descriptions (nets/arch.h): a rejected text must be an alvinn::Error;
// an accepted one must describe itself (its layers' own words) in a text that builds the
// same network again.
#include <string>

#include "nets/arch.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// The network in the architecture grammar, from what its layers say they are.
std::string describe(const alvinn::nets::Network& net) {
  const alvinn::nets::SampleShape in = net.input_shape();
  std::string s = "in " + std::to_string(in.c) + "x" + std::to_string(in.h) + "x" +
                  std::to_string(in.w);
  for (std::size_t i = 0; i < net.layer_count(); ++i) s += " | " + net.layer(i).describe();
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  alvinn::fuzz::one_input([&] {
    const std::string text(alvinn::fuzz::as_text(data, size));
    const alvinn::nets::Network net = alvinn::nets::build_network(text, "fuzz-arch");
    alvinn::fuzz::round_trip([&] {
      const std::string words = describe(net);
      const alvinn::nets::Network again = alvinn::nets::build_network(words, "round-trip");
      if (describe(again) != words || again.param_count() != net.param_count() ||
          again.output_shape() != net.output_shape()) {
        alvinn::fuzz::round_trip_failed("'" + text + "' -> '" + words + "'");
      }
    });
  });
  return 0;
}
