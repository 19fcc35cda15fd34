// Fuzzes architecture descriptions (nets/arch.h): a rejected text must be an alvinn::Error;
// an accepted one must describe itself (its layers' own words) in a text that builds the
// same network again. Texts within the size limits can still ask for tens of millions of
// parameters (hundreds of MB to zero, seconds per input under ASan: the first "slow unit"
// found): those are counted (architecture_parameters, the same parser) but not built.
#include <string>

#include "nets/arch.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

// Largest network the harness builds [parameters]: far above the built-in CNN's ~84k.
constexpr std::size_t kMaxBuiltParameters = std::size_t{1} << 20;

// The network in the architecture grammar, from what its layers say they are.
std::string describe(const alvinn::nets::Network& net) {
  const alvinn::nets::SampleShape in = net.input_shape();
  std::string s =
      "in " + std::to_string(in.c) + "x" + std::to_string(in.h) + "x" + std::to_string(in.w);
  for (std::size_t i = 0; i < net.layer_count(); ++i) s += " | " + net.layer(i).describe();
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  alvinn::fuzz::one_input([&] {
    const std::string text(alvinn::fuzz::as_text(data, size));
    const std::size_t params = alvinn::nets::architecture_parameters(text, "fuzz-arch");
    if (params > kMaxBuiltParameters) return;
    const alvinn::nets::Network net = alvinn::nets::build_network(text, "fuzz-arch");
    alvinn::fuzz::round_trip([&] {
      if (net.param_count() != params)
        alvinn::fuzz::round_trip_failed("'" + text + "': counted " + std::to_string(params) +
                                        " parameters, built " + std::to_string(net.param_count()));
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
