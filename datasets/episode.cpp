#include "datasets/episode.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "common/error.h"

namespace alvinn::datasets {

void Episode::append(const Step& s, std::span<const uint8_t> frame, std::span<const float> output) {
  ALVINN_CHECK_MSG(frame.size() == frame_bytes(), "frame size does not match rows x cols x C");
  frames.insert(frames.end(), frame.begin(), frame.end());
  time_s.push_back(s.time_s);
  expert_curvature_per_m.push_back(s.expert_curvature_per_m);
  expert_bin.push_back(s.expert_bin);
  driver_curvature_per_m.push_back(s.driver_curvature_per_m);
  driver_is_expert.push_back(s.driver_is_expert ? 1 : 0);
  driver_output.insert(driver_output.end(), output.begin(), output.end());
  x_m.push_back(s.x_m);
  y_m.push_back(s.y_m);
  heading_rad.push_back(s.heading_rad);
  speed_mps.push_back(s.speed_mps);
  lateral_offset_m.push_back(s.lateral_offset_m);
  heading_error_rad.push_back(s.heading_error_rad);
  intervention.push_back(s.intervention ? 1 : 0);
  // Steps appended to an episode read without commands keep it without (all follow-lane).
  if (!commands.empty() || steps() == 1) commands.push_back(s.command);
}

Step Episode::step(size_t i) const {
  ALVINN_CHECK(i < steps());
  Step s;
  s.time_s = time_s[i];
  s.expert_curvature_per_m = expert_curvature_per_m[i];
  s.expert_bin = expert_bin[i];
  s.driver_curvature_per_m = driver_curvature_per_m[i];
  s.driver_is_expert = driver_is_expert[i] != 0;
  s.x_m = x_m[i];
  s.y_m = y_m[i];
  s.heading_rad = heading_rad[i];
  s.speed_mps = speed_mps[i];
  s.lateral_offset_m = lateral_offset_m[i];
  s.heading_error_rad = heading_error_rad[i];
  s.intervention = intervention[i] != 0;
  s.command = command(i);
  return s;
}

namespace {
void check_len(std::vector<std::string>& out, const char* name, size_t got, size_t want) {
  if (got != want)
    out.push_back(std::string(name) + " has " + std::to_string(got) + " entries, expected " +
                  std::to_string(want));
}

// The first label of `v` that is not finite or beyond kMaxLabelCurvaturePerM, as a problem.
void check_labels(std::vector<std::string>& out, const char* name, const std::vector<double>& v) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (std::isfinite(v[i]) && std::fabs(v[i]) <= kMaxLabelCurvaturePerM) continue;
    char value[32];
    std::snprintf(value, sizeof value, "%g", v[i]);
    out.push_back(std::string(name) + "[" + std::to_string(i) + "] = " + value +
                  " is not a curvature label (finite, |value| <= 1 1/m)");
    return;
  }
}
}  // namespace

std::vector<std::string> Episode::problems() const {
  std::vector<std::string> p;
  if (rows <= 0 || cols <= 0 || channels <= 0 || rows > kMaxFrameSide || cols > kMaxFrameSide ||
      channels > kMaxFrameChannels)
    p.push_back("frame geometry " + std::to_string(rows) + "x" + std::to_string(cols) + "x" +
                std::to_string(channels) + " is not in 1.." + std::to_string(kMaxFrameSide) +
                " x 1.." + std::to_string(kMaxFrameSide) + " x 1.." +
                std::to_string(kMaxFrameChannels));
  if (!bins.valid())
    p.push_back("bin layout needs 2.." + std::to_string(kMaxBins) +
                " bins, kappa_max > 0 and sigma > 0 (has " + std::to_string(bins.count) + " bins)");
  if (!(control_rate_hz > 0 && control_rate_hz <= 1000))
    p.push_back("control rate must be in (0, 1000] Hz");
  if (!(beta >= 0 && beta <= 1)) p.push_back("beta must lie in [0, 1]");
  const size_t n = steps();
  if (!p.empty()) return p;
  check_len(p, "frames (bytes)", frames.size(), n * frame_bytes());
  check_len(p, "expert_curvature_per_m", expert_curvature_per_m.size(), n);
  check_len(p, "expert_bin", expert_bin.size(), n);
  check_len(p, "driver_curvature_per_m", driver_curvature_per_m.size(), n);
  check_len(p, "driver_is_expert", driver_is_expert.size(), n);
  if (!driver_output.empty()) check_len(p, "driver_output", driver_output.size(), n * bins.count);
  check_len(p, "pose x_m", x_m.size(), n);
  check_len(p, "pose y_m", y_m.size(), n);
  check_len(p, "pose heading_rad", heading_rad.size(), n);
  check_len(p, "pose speed_mps", speed_mps.size(), n);
  check_len(p, "lateral_offset_m", lateral_offset_m.size(), n);
  check_len(p, "heading_error_rad", heading_error_rad.size(), n);
  check_len(p, "intervention", intervention.size(), n);
  if (!infractions.empty()) check_len(p, "infractions", infractions.size(), n);
  if (!commands.empty()) {
    check_len(p, "commands", commands.size(), n);
    for (size_t i = 0; i < commands.size(); ++i) {
      if (commands[i] < kCommandCount) continue;
      p.push_back("commands[" + std::to_string(i) + "] = " + std::to_string(commands[i]) +
                  " is not a route command (0 follow-lane, 1 left, 2 right, 3 straight)");
      break;
    }
  }
  check_labels(p, "expert_curvature_per_m", expert_curvature_per_m);
  check_labels(p, "recovery expert_curvature_per_m", recovery.expert_curvature_per_m);
  for (size_t i = 0; i < expert_bin.size(); ++i)
    if (expert_bin[i] < 0 || expert_bin[i] >= bins.count) {
      p.push_back("expert_bin[" + std::to_string(i) + "] = " + std::to_string(expert_bin[i]) +
                  " is outside 0.." + std::to_string(bins.count - 1));
      break;
    }
  const size_t m = recovery.count();
  check_len(p, "recovery frames (bytes)", recovery.frames.size(), m * frame_bytes());
  check_len(p, "recovery expert_bin", recovery.expert_bin.size(), m);
  check_len(p, "recovery shift_m", recovery.shift_m.size(), m);
  check_len(p, "recovery yaw_rad", recovery.yaw_rad.size(), m);
  check_len(p, "recovery source_step", recovery.source_step.size(), m);
  for (size_t i = 0; i < recovery.source_step.size(); ++i)
    if (recovery.source_step[i] < 0 || size_t(recovery.source_step[i]) >= n) {
      p.push_back("recovery source_step[" + std::to_string(i) + "] is not a step index");
      break;
    }
  for (size_t i = 0; i < recovery.expert_bin.size(); ++i)
    if (recovery.expert_bin[i] < 0 || recovery.expert_bin[i] >= bins.count) {
      p.push_back("recovery expert_bin[" + std::to_string(i) + "] is outside the bins");
      break;
    }
  if (map.lanes() > 0 || !map.lane_offsets.empty() || !map.points_xy_m.empty()) {
    const size_t points = map.points_xy_m.size() / 2;
    if (map.points_xy_m.size() % 2 != 0) p.push_back("map points_xy_m has an odd length");
    check_len(p, "map lane_offsets", map.lane_offsets.size(), map.lanes() + 1);
    if (map.lane_offsets.size() == map.lanes() + 1) {
      bool ok = map.lane_offsets.front() == 0 && size_t(map.lane_offsets.back()) == points;
      for (size_t l = 0; ok && l < map.lanes(); ++l)
        ok = map.lane_offsets[l] <= map.lane_offsets[l + 1];
      if (!ok) p.push_back("map lane_offsets are not a non-decreasing 0..points sequence");
    }
  }
  if (!traffic.offsets.empty()) {
    check_len(p, "traffic offsets", traffic.offsets.size(), n + 1);
    if (traffic.boxes.size() % 5 != 0) p.push_back("traffic boxes length is not a multiple of 5");
    if (traffic.offsets.size() == n + 1) {
      bool ok = traffic.offsets.front() == 0 &&
                size_t(traffic.offsets.back()) == traffic.boxes.size() / 5;
      for (size_t i = 0; ok && i < n; ++i) ok = traffic.offsets[i] <= traffic.offsets[i + 1];
      if (!ok) p.push_back("traffic offsets are not a non-decreasing 0..boxes sequence");
    }
  }
  return p;
}

}  // namespace alvinn::datasets
