#include "datasets/video_composer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace alvinn::datasets {

namespace {

const cv::Scalar kBackground(24, 24, 24);
const cv::Scalar kGrass(40, 62, 40);
const cv::Scalar kRoad(92, 92, 92);
const cv::Scalar kExpert(90, 220, 90);   // green
const cv::Scalar kLearner(0, 165, 255);  // orange
const cv::Scalar kNet(255, 200, 60);     // light blue
const cv::Scalar kAlarm(40, 40, 235);    // red
const cv::Scalar kText(235, 235, 235);
constexpr int kHudHeight = 36;     // [px]
constexpr size_t kFlashSteps = 5;  // flash length after an intervention [steps]

int even(int v) { return v + (v & 1); }

}  // namespace

double curvature_to_bin_position(double curvature_per_m, const BinLayout& bins) {
  if (!bins.uniform()) {
    // Warped bins: the layout's own position, so the display shows the bins the network has.
    const double k =
        std::clamp(curvature_per_m, -double(bins.kappa_max_per_m), double(bins.kappa_max_per_m));
    return std::clamp(double(bins.position(float(k))), 0.0, double(bins.count - 1));
  }
  const double u = std::clamp(curvature_per_m / bins.kappa_max_per_m, -1.0, 1.0);
  return (u + 1.0) * 0.5 * (bins.count - 1);
}

double decode_bin_position(const float* a, int n) {
  int peak = 0;
  for (int b = 1; b < n; ++b)
    if (a[b] > a[peak]) peak = b;
  double num = 0, den = 0;
  for (int b = std::max(0, peak - 2); b <= std::min(n - 1, peak + 2); ++b) {
    const double w = std::max(0.0f, a[b]);
    num += w * b;
    den += w;
  }
  return den > 0 ? num / den : double(peak);
}

VideoComposer::VideoComposer(const Episode& episode, const VideoLayout& layout)
    : e_(episode), layout_(layout) {
  if (layout.scale < 1 || layout.scale > 40)
    throw Error("video: scale must lie in 1..40, got " + std::to_string(layout.scale));
  const auto problems = episode.problems();
  if (!problems.empty()) throw Error("video: inconsistent episode: " + problems.front());
  if (episode.channels != 1 && episode.channels != 3 && episode.channels != 4)
    throw Error("video: frames with " + std::to_string(episode.channels) +
                " channels cannot be shown (1, 3 or 4)");
  const int s = layout.scale;
  const int cam_w = e_.cols * s, cam_h = e_.rows * s;
  const int bins_h = layout.show_bins ? even(std::max(64, cam_h / 2)) : 0;
  const int left_h = cam_h + bins_h;
  const int map_w = layout.show_map ? even(left_h) : 0;
  // A third line (the infractions) when the episode recorded them.
  const bool third = e_.infractions.size() == e_.steps() && !e_.infractions.empty();
  const int hud_h = layout.show_hud ? kHudHeight + (third ? 16 : 0) : 0;
  size_ = cv::Size(even(cam_w + map_w), even(hud_h + left_h));
  hud_rect_ = cv::Rect(0, 0, size_.width, hud_h);
  camera_rect_ = cv::Rect(0, hud_h, cam_w, cam_h);
  bins_rect_ = cv::Rect(0, hud_h + cam_h, cam_w, bins_h);
  map_rect_ = cv::Rect(cam_w, hud_h, map_w, size_.height - hud_h);
  if (layout.show_map) prepare_map();
}

cv::Point2f VideoComposer::to_map(double x_m, double y_m) const {
  return cv::Point2f(float((x_m - map_x0_) * map_px_per_m_),
                     float((map_y1_ - y_m) * map_px_per_m_));
}

void VideoComposer::prepare_map() {
  // The view follows the trajectory (plus a margin), not the whole road network, so a
  // city-sized network still shows the car's surroundings.
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (e_.steps() > 0) {
    x0 = *std::min_element(e_.x_m.begin(), e_.x_m.end());
    x1 = *std::max_element(e_.x_m.begin(), e_.x_m.end());
    y0 = *std::min_element(e_.y_m.begin(), e_.y_m.end());
    y1 = *std::max_element(e_.y_m.begin(), e_.y_m.end());
  } else if (!e_.map.points_xy_m.empty()) {
    x0 = x1 = e_.map.points_xy_m[0];
    y0 = y1 = e_.map.points_xy_m[1];
    for (size_t i = 0; i + 1 < e_.map.points_xy_m.size(); i += 2) {
      x0 = std::min(x0, e_.map.points_xy_m[i]);
      x1 = std::max(x1, e_.map.points_xy_m[i]);
      y0 = std::min(y0, e_.map.points_xy_m[i + 1]);
      y1 = std::max(y1, e_.map.points_xy_m[i + 1]);
    }
  }
  const double margin_m = 20.0, min_extent_m = 60.0;
  const double extent = std::max({x1 - x0, y1 - y0, min_extent_m}) + 2 * margin_m;
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  map_px_per_m_ = std::min(map_rect_.width, map_rect_.height) / extent;
  map_x0_ = cx - 0.5 * map_rect_.width / map_px_per_m_;
  map_y1_ = cy + 0.5 * map_rect_.height / map_px_per_m_;

  map_static_.create(map_rect_.size(), CV_8UC3);
  map_static_.setTo(kGrass);
  std::vector<cv::Point> line;
  for (size_t l = 0; l < e_.map.lanes(); ++l) {
    line.clear();
    for (int32_t p = e_.map.lane_offsets[l]; p < e_.map.lane_offsets[l + 1]; ++p) {
      const cv::Point2f q =
          to_map(e_.map.points_xy_m[2 * size_t(p)], e_.map.points_xy_m[2 * size_t(p) + 1]);
      line.emplace_back(int(std::lround(q.x)), int(std::lround(q.y)));
    }
    const int width = std::max(1, int(std::lround(e_.map.lane_widths_m[l] * map_px_per_m_)));
    cv::polylines(map_static_, line, false, kRoad, width, cv::LINE_AA);
  }
  for (size_t l = 0; l < e_.map.lanes(); ++l) {
    line.clear();
    for (int32_t p = e_.map.lane_offsets[l]; p < e_.map.lane_offsets[l + 1]; ++p) {
      const cv::Point2f q =
          to_map(e_.map.points_xy_m[2 * size_t(p)], e_.map.points_xy_m[2 * size_t(p) + 1]);
      line.emplace_back(int(std::lround(q.x)), int(std::lround(q.y)));
    }
    cv::polylines(map_static_, line, false, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  }
  map_static_.copyTo(map_trail_);
  trail_upto_ = 0;
}

void VideoComposer::compose(size_t step, cv::Mat& out, const float* saliency) {
  ALVINN_CHECK(step < e_.steps());
  out.create(size_, CV_8UC3);
  out.setTo(kBackground);
  cv::Mat camera = out(camera_rect_);
  draw_camera(step, camera, saliency);
  if (layout_.show_bins) {
    cv::Mat bins = out(bins_rect_);
    draw_bins(step, bins);
  }
  if (layout_.show_map) {
    cv::Mat map = out(map_rect_);
    draw_map(step, map);
  }
  if (layout_.show_hud) {
    cv::Mat hud = out(hud_rect_);
    draw_hud(step, hud);
  }
  // Flash: a red frame around everything for a few steps after an intervention.
  for (size_t k = 0; k < kFlashSteps && k <= step; ++k)
    if (e_.intervention[step - k]) {
      // Thickness is centred on the edge: half of it (4 px) is visible.
      cv::rectangle(out, cv::Rect(0, 0, size_.width, size_.height), kAlarm, 8);
      break;
    }
}

void VideoComposer::draw_camera(size_t step, cv::Mat& roi, const float* saliency) {
  const int type = CV_MAKETYPE(CV_8U, e_.channels);
  const cv::Mat src(e_.rows, e_.cols, type, const_cast<uint8_t*>(e_.frame(step)));
  if (e_.channels == 1)
    cv::cvtColor(src, small_bgr_, cv::COLOR_GRAY2BGR);
  else if (e_.channels == 3)
    cv::cvtColor(src, small_bgr_, cv::COLOR_RGB2BGR);
  else
    cv::cvtColor(src, small_bgr_, cv::COLOR_RGBA2BGR);
  if (saliency) {
    const cv::Mat heat(e_.rows, e_.cols, CV_32F, const_cast<float*>(saliency));
    heat.convertTo(heat_u8_, CV_8U, 255.0);
    cv::applyColorMap(heat_u8_, heat_bgr_, cv::COLORMAP_JET);
    cv::addWeighted(small_bgr_, 0.55, heat_bgr_, 0.45, 0.0, small_bgr_);
  }
  cv::resize(small_bgr_, roi, roi.size(), 0, 0, cv::INTER_NEAREST);
}

void VideoComposer::draw_bins(size_t step, cv::Mat& roi) {
  roi.setTo(kBackground);
  const int n = e_.bins.count;
  const double bw = double(roi.cols) / n;
  const int top = 14, bottom = roi.rows - 4, h = bottom - top;
  // Left turns (high bins, positive curvature) on the left, as the driver sees them.
  auto x_of = [&](double pos) { return int(std::lround((n - 1 - pos + 0.5) * bw)); };
  if (!e_.driver_output.empty()) {
    const float* a = e_.driver_output.data() + step * size_t(n);
    const float peak = std::max(1e-6f, *std::max_element(a, a + n));
    for (int b = 0; b < n; ++b) {
      const int bar = int(std::lround(std::max(0.0f, a[b]) / peak * h));
      const int x = int(std::lround((n - 1 - b) * bw));
      cv::rectangle(roi, cv::Rect(x + 1, bottom - bar, std::max(1, int(bw) - 1), bar),
                    kLearner * 0.75, cv::FILLED);
    }
    const int xn = x_of(decode_bin_position(a, n));
    const cv::Point mark[3] = {{xn - 5, 2}, {xn + 5, 2}, {xn, 11}};
    cv::fillConvexPoly(roi, mark, 3, kNet, cv::LINE_AA);
  }
  // The expert's target: a Gaussian hump over the bins (ALVINN's smeared target).
  const double pe = curvature_to_bin_position(e_.expert_curvature_per_m[step], e_.bins);
  cv::Point hump[64];
  const int points = std::min(64, 2 * n);
  for (int i = 0; i < points; ++i) {
    const double pos = (n - 1) * double(i) / (points - 1);
    const double g = std::exp(-0.5 * std::pow((pos - pe) / e_.bins.sigma_bins, 2));
    hump[i] = cv::Point(x_of(pos), bottom - int(std::lround(g * h)));
  }
  const cv::Point* curves[1] = {hump};
  cv::polylines(roi, curves, &points, 1, false, kExpert, 2, cv::LINE_AA);
  const double pd = curvature_to_bin_position(e_.driver_curvature_per_m[step], e_.bins);
  cv::line(roi, {x_of(pe), top}, {x_of(pe), bottom}, kExpert, 1);
  cv::line(roi, {x_of(pd), top}, {x_of(pd), bottom}, e_.driver_is_expert[step] ? kText : kLearner,
           2);
  cv::line(roi, {roi.cols / 2, bottom}, {roi.cols / 2, bottom - 6}, kText, 1);
  cv::putText(roi, "L", {6, 12}, cv::FONT_HERSHEY_PLAIN, 0.9, kText, 1);
  cv::putText(roi, "R", {roi.cols - 14, 12}, cv::FONT_HERSHEY_PLAIN, 0.9, kText, 1);
}

void VideoComposer::draw_map(size_t step, cv::Mat& roi) {
  if (step + 1 < trail_upto_) {
    map_static_.copyTo(map_trail_);
    trail_upto_ = 0;
  }
  // Extend the trail to `step`; no segment across an intervention (the car was reset).
  for (size_t i = trail_upto_; i <= step; ++i) {
    const cv::Point2f p = to_map(e_.x_m[i], e_.y_m[i]);
    if (i > 0 && !e_.intervention[i]) {
      const cv::Point2f q = to_map(e_.x_m[i - 1], e_.y_m[i - 1]);
      cv::line(map_trail_, q, p, e_.driver_is_expert[i] ? kExpert : kLearner, 2, cv::LINE_AA);
    }
    if (e_.intervention[i]) {
      cv::drawMarker(map_trail_, p, kAlarm, cv::MARKER_TILTED_CROSS, 12, 2);
    }
  }
  trail_upto_ = step + 1;
  map_trail_.copyTo(roi);
  // Other vehicles of this step, then the ego car as a triangle pointing along heading.
  if (!e_.traffic.offsets.empty()) {
    for (int32_t k = e_.traffic.offsets[step]; k < e_.traffic.offsets[step + 1]; ++k) {
      const double* b = e_.traffic.boxes.data() + 5 * size_t(k);
      const double c = std::cos(b[2]), s = std::sin(b[2]), hl = 0.5 * b[3], hw = 0.5 * b[4];
      cv::Point corners[4];
      const double dx[4] = {hl, hl, -hl, -hl}, dy[4] = {hw, -hw, -hw, hw};
      for (int j = 0; j < 4; ++j) {
        const cv::Point2f q = to_map(b[0] + c * dx[j] - s * dy[j], b[1] + s * dx[j] + c * dy[j]);
        corners[j] = cv::Point(int(std::lround(q.x)), int(std::lround(q.y)));
      }
      cv::fillConvexPoly(roi, corners, 4, cv::Scalar(210, 210, 210), cv::LINE_AA);
    }
  }
  const double c = std::cos(e_.heading_rad[step]), s = std::sin(e_.heading_rad[step]);
  const double len_m = std::max(4.5, 9.0 / map_px_per_m_), wid_m = 0.5 * len_m;
  const double px[3] = {len_m * 0.6, -len_m * 0.4, -len_m * 0.4};
  const double py[3] = {0, wid_m * 0.5, -wid_m * 0.5};
  cv::Point tri[3];
  for (int j = 0; j < 3; ++j) {
    const cv::Point2f q =
        to_map(e_.x_m[step] + c * px[j] - s * py[j], e_.y_m[step] + s * px[j] + c * py[j]);
    tri[j] = cv::Point(int(std::lround(q.x)), int(std::lround(q.y)));
  }
  cv::fillConvexPoly(roi, tri, 3, e_.driver_is_expert[step] ? kExpert : kLearner, cv::LINE_AA);
  const cv::Point* outline[1] = {tri};
  const int three = 3;
  cv::polylines(roi, outline, &three, 1, true, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

std::string hud_run_label(const Episode& e) {
  if (!e.driver.empty()) return e.driver;
  char text[64];
  std::snprintf(text, sizeof text, "DAgger it %d  beta %.2f", e.dagger_iteration, e.beta);
  return text;
}

void VideoComposer::draw_hud(size_t step, cv::Mat& roi) {
  const bool flash = e_.intervention[step] != 0;
  roi.setTo(flash ? kAlarm * 0.8 : cv::Scalar(0, 0, 0));
  char line[256];
  std::snprintf(line, sizeof line, "t %6.1f s  v %4.1f m/s  lat %+5.2f m  %s", e_.time_s[step],
                e_.speed_mps[step], e_.lateral_offset_m[step],
                e_.driver_is_expert[step] ? "EXPERT drives" : "NET drives");
  cv::putText(roi, line, {8, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.42, kText, 1, cv::LINE_AA);
  std::snprintf(line, sizeof line, "%s  step %zu/%zu%s%s", hud_run_label(e_).c_str(), step + 1,
                e_.steps(), hud_command(e_, step).c_str(), flash ? "  INTERVENTION" : "");
  cv::putText(roi, line, {8, 31}, cv::FONT_HERSHEY_SIMPLEX, 0.42, kText, 1, cv::LINE_AA);
  if (e_.infractions.size() == e_.steps()) {
    std::snprintf(line, sizeof line, "%s", hud_infractions(e_, step).c_str());
    cv::putText(roi, line, {8, 46}, cv::FONT_HERSHEY_SIMPLEX, 0.42, kText, 1, cv::LINE_AA);
  }
}

std::string hud_command(const Episode& e, size_t step) {
  if (e.commands.size() != e.steps() || step >= e.steps()) return "";
  static const char* const kNames[kCommandCount] = {"follow", "LEFT", "RIGHT", "STRAIGHT",
                                                    "CHANGE-L", "CHANGE-R"};
  const uint8_t c = e.commands[step];
  return std::string("  cmd ") + (c < kCommandCount ? kNames[c] : "?");
}

std::string hud_infractions(const Episode& e, size_t step) {
  if (e.infractions.size() != e.steps() || step >= e.steps()) return "";
  int counts[5] = {0, 0, 0, 0, 0};
  for (size_t i = 0; i <= step; ++i)
    for (int b = 0; b < 5; ++b) counts[b] += (e.infractions[i] >> b) & 1;
  // Name what happened in the last half second.
  const size_t recent = static_cast<size_t>(std::max(1.0, 0.5 * e.control_rate_hz));
  uint8_t now = 0;
  for (size_t i = step + 1 > recent ? step + 1 - recent : 0; i <= step; ++i) now |= e.infractions[i];
  static const char* const kNames[5] = {"COLLISION", "RED LIGHT", "FAILED TO YIELD", "MISSED TURN",
                                        "OFF ROAD"};
  char text[160];
  std::snprintf(text, sizeof text, "coll %d  red %d  yield %d  missed %d  off-road %d", counts[0],
                counts[1], counts[2], counts[3], counts[4]);
  std::string out = text;
  for (int b = 0; b < 5; ++b)
    if ((now >> b) & 1) out += std::string("  ") + kNames[b];
  return out;
}

}  // namespace alvinn::datasets
