#include "drive/camera/model_camera.h"

#include "common/error.h"
#include "nets/model.h"

namespace alvinn::drive {

render::CameraConfig camera_for_model(const nets::Model& model, const std::string& source) {
  return camera_for_input(model.input.channels, model.input.height, model.input.width, source);
}

render::CameraConfig camera_for_input(int channels, int rows, int cols, const std::string& source) {
  render::CameraConfig camera;
  camera.rows = rows;
  camera.cols = cols;
  if (channels == 3) {
    camera.colour = render::ColourMode::kRgb;
  } else if (channels != 1) {
    throw Error(source, "model input has " + std::to_string(channels) +
                            " channels; the camera gives 1 (gray) or 3 (rgb)");
  }
  render::validate(camera, source);
  return camera;
}

}  // namespace alvinn::drive
