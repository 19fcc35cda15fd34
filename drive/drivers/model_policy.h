#pragma once
// The policy of a model file, whichever format: an ONNX graph (a name ending in ".onnx",
// drive/drivers/onnx_policy.h) or an alvinn model file (drive/drivers/net_policy.h), with
// the camera it needs and the bins its outputs use. What `--policy FILE` and an episode's
// driver are built from.

#include <filesystem>
#include <memory>
#include <optional>

#include "drive/drivers/policy.h"
#include "nets/bins.h"
#include "render/camera.h"

namespace alvinn::drive {

// True when `file` is read as an ONNX graph (its extension is ".onnx", any case).
bool is_onnx_file(const std::filesystem::path& file);

// A loaded model policy.
struct ModelPolicy {
  std::unique_ptr<Policy> policy;
  render::CameraConfig camera;          // the frames it takes (camera_for_input)
  std::optional<nets::BinLayout> bins;  // its output bins, when it has a bins head
};

// Loads and checks `file` (alvinn::Error naming it when it is missing, bad, breaks the ONNX
// contract, or takes frames no camera makes).
ModelPolicy load_model_policy(const std::filesystem::path& file);

}  // namespace alvinn::drive
