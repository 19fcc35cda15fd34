#include "render/camera.h"

#include <cmath>
#include <numbers>

#include "common/error.h"

namespace alvinn::render {

int channels(ColourMode mode) { return mode == ColourMode::kRgb ? 3 : 1; }

ColourMode parse_colour_mode(const std::string& text, const std::string& where) {
  if (text == "gray" || text == "grey") return ColourMode::kGray;
  if (text == "rgb") return ColourMode::kRgb;
  if (text == "blue") return ColourMode::kBlue;
  throw Error(where, "colour mode '" + text + "' is not one of gray, rgb, blue");
}

std::vector<std::string> problems(const CameraConfig& c) {
  std::vector<std::string> out;
  if (!(c.height_m > 0 && c.height_m < 100)) out.push_back("height_m must be in (0, 100)");
  if (!(c.pitch_down_deg > -89 && c.pitch_down_deg < 89))
    out.push_back("pitch_down_deg must be in (-89, 89)");
  if (!(c.hfov_deg > 1 && c.hfov_deg < 170)) out.push_back("hfov_deg must be in (1, 170)");
  if (!std::isfinite(c.forward_m) || !std::isfinite(c.left_m))
    out.push_back("forward_m and left_m must be finite");
  if (c.rows < 1 || c.rows > 1024) out.push_back("rows must be in [1, 1024]");
  if (c.cols < 1 || c.cols > 1024) out.push_back("cols must be in [1, 1024]");
  if (c.supersample < 1 || c.supersample > 16) out.push_back("supersample must be in [1, 16]");
  if (!(c.near_m > 0)) out.push_back("near_m must be positive");
  if (!(c.far_m > c.near_m)) out.push_back("far_m must exceed near_m");
  if (!(c.road_draw_m > 0)) out.push_back("road_draw_m must be positive");
  return out;
}

void validate(const CameraConfig& config, const std::string& where) {
  const auto list = problems(config);
  if (list.empty()) return;
  std::string msg = "invalid camera:";
  for (const auto& p : list) msg += " " + p + ";";
  msg.pop_back();
  throw Error(where, msg);
}

CameraPose mount(const CameraConfig& config, double x, double y, double heading_rad,
                 double height_offset_m, double pitch_offset_rad) {
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  CameraPose pose;
  pose.x = x + c * config.forward_m - s * config.left_m;
  pose.y = y + s * config.forward_m + c * config.left_m;
  pose.z = config.height_m + height_offset_m;
  pose.heading_rad = heading_rad;
  pose.pitch_down_rad = config.pitch_down_deg * std::numbers::pi / 180.0 + pitch_offset_rad;
  return pose;
}

}  // namespace alvinn::render
