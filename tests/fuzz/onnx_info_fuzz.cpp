// Fuzzes the ONNX declarations reader (nets/onnx/onnx_model.h) and the policy contract's
// checks on what it read (drive/drivers/onnx_policy.h) on raw bytes: a policy file is outside
// input, and both must reject anything malformed with an alvinn::Error, never read past the
// bytes or crash. (OpenCV's own ONNX importer, which loads an accepted file after this, is
// not ours to fuzz.)
#include "drive/drivers/onnx_policy.h"
#include "nets/onnx/onnx_model.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  alvinn::fuzz::one_input([&] {
    const auto info = alvinn::nets::onnx::read_graph_info({data, size}, "fuzz.onnx");
    alvinn::drive::read_onnx_contract(info, "fuzz.onnx");
  });
  return 0;
}
