// Fuzzes the model-file reader (nets/model_file.h) on raw bytes, and on the same bytes with
// the checksum made right (so mutations get past it and reach the fields): a rejected input
// must be an alvinn::Error; an accepted one must serialise back to bytes that parse to the
// same model.
#include <cstring>
#include <vector>

#include "common/hash.h"
#include "nets/model_file.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

void check(std::span<const std::uint8_t> bytes) {
  alvinn::fuzz::one_input([&] {
    const alvinn::nets::Model m = alvinn::nets::parse_model(bytes, "fuzz.alv");
    alvinn::fuzz::round_trip([&] {
      const std::vector<std::uint8_t> written = alvinn::nets::serialize_model(m);
      const alvinn::nets::Model again = alvinn::nets::parse_model(written, "round-trip.alv");
      if (alvinn::nets::serialize_model(again) != written) {
        alvinn::fuzz::round_trip_failed("model file");
      }
    });
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check({data, size});
  if (size >= 8) {
    std::vector<std::uint8_t> fixed(data, data + size);
    const std::uint64_t sum = alvinn::fnv1a64({fixed.data(), size - 8});
    std::memcpy(fixed.data() + size - 8, &sum, 8);
    check(fixed);
  }
  return 0;
}
