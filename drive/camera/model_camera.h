#pragma once
// The camera a network policy needs: the default ego camera with the frame size and colour
// mode of the model's input, so that whatever drives a model file renders what it expects.

#include <string>

#include "render/camera.h"

namespace alvinn::nets {
struct Model;
}

namespace alvinn::drive {

// The default CameraConfig with rows, cols and colour taken from `model`'s input spec.
// Throws alvinn::Error naming `source` when the input has a channel count no camera
// produces (only 1 = gray and 3 = rgb exist).
render::CameraConfig camera_for_model(const nets::Model& model, const std::string& source);

// The default CameraConfig for frames of rows × cols × channels (any policy's input, e.g. an
// ONNX graph's); the same errors, naming `source`.
render::CameraConfig camera_for_input(int channels, int rows, int cols, const std::string& source);

}  // namespace alvinn::drive
