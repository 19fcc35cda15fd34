#include "drive/drivers/model_policy.h"

#include <algorithm>
#include <cctype>

#include "drive/camera/model_camera.h"
#include "drive/drivers/net_policy.h"
#include "drive/drivers/onnx_policy.h"
#include "nets/model.h"

namespace alvinn::drive {

bool is_onnx_file(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext == ".onnx";
}

ModelPolicy load_model_policy(const std::filesystem::path& file) {
  ModelPolicy m;
  if (is_onnx_file(file)) {
    auto p = std::make_unique<OnnxPolicy>(file);
    const OnnxContract& c = p->contract();
    m.camera = camera_for_input(c.channels, c.rows, c.cols, file.string());
    if (!c.curvature && c.head == nets::HeadKind::kBins) m.bins = c.bins;
    m.policy = std::move(p);
    return m;
  }
  auto p = std::make_unique<NetPolicy>(file);
  m.camera = camera_for_model(p->model(), file.string());
  if (p->model().head == nets::HeadKind::kBins) m.bins = p->model().bins;
  m.policy = std::move(p);
  return m;
}

}  // namespace alvinn::drive
