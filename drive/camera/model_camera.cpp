#include "drive/camera/model_camera.h"

#include "common/error.h"
#include "nets/model.h"

namespace alvinn::drive {

render::CameraConfig camera_for_model(const nets::Model& model, const std::string& source) {
  render::CameraConfig camera;
  camera.rows = model.input.height;
  camera.cols = model.input.width;
  if (model.input.channels == 3) {
    camera.colour = render::ColourMode::kRgb;
  } else if (model.input.channels != 1) {
    throw Error(source, "model input has " + std::to_string(model.input.channels) +
                            " channels; the camera gives 1 (gray) or 3 (rgb)");
  }
  render::validate(camera, source);
  return camera;
}

}  // namespace alvinn::drive
