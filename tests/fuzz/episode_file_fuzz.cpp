// Fuzzes episode files through the HDF5 reader (datasets/episode_file.h): a rejected file
// must be an alvinn::Error; an accepted one must be written again and read back to the same
// episode, and its header must agree with it.
#include <cstring>
#include <string>
#include <vector>

#include "datasets/episode_file.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

using alvinn::datasets::Episode;

// Same bytes (NaN equals NaN: the file stores bits).
template <class T>
bool same(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// The first field where two episodes differ, or "".
std::string difference(const Episode& a, const Episode& b) {
  if (a.rows != b.rows || a.cols != b.cols || a.channels != b.channels) return "geometry";
  if (!same(a.frames, b.frames)) return "frames";
  if (!same(a.time_s, b.time_s) || !same(a.expert_curvature_per_m, b.expert_curvature_per_m) ||
      !same(a.expert_bin, b.expert_bin) ||
      !same(a.driver_curvature_per_m, b.driver_curvature_per_m) ||
      !same(a.driver_is_expert, b.driver_is_expert) || !same(a.driver_output, b.driver_output))
    return "labels";
  if (!same(a.x_m, b.x_m) || !same(a.y_m, b.y_m) || !same(a.heading_rad, b.heading_rad) ||
      !same(a.speed_mps, b.speed_mps) || !same(a.lateral_offset_m, b.lateral_offset_m) ||
      !same(a.heading_error_rad, b.heading_error_rad) || !same(a.intervention, b.intervention))
    return "poses";
  const auto& r = a.recovery;
  const auto& s = b.recovery;
  if (!same(r.frames, s.frames) || !same(r.expert_curvature_per_m, s.expert_curvature_per_m) ||
      !same(r.expert_bin, s.expert_bin) || !same(r.shift_m, s.shift_m) ||
      !same(r.yaw_rad, s.yaw_rad) || !same(r.source_step, s.source_step))
    return "recovery views";
  if (!same(a.map.points_xy_m, b.map.points_xy_m) ||
      !same(a.map.lane_offsets, b.map.lane_offsets) ||
      !same(a.map.lane_widths_m, b.map.lane_widths_m))
    return "map";
  if (!same(a.traffic.offsets, b.traffic.offsets) || !same(a.traffic.boxes, b.traffic.boxes))
    return "traffic";
  if (a.scenario != b.scenario || a.seed != b.seed || a.dagger_iteration != b.dagger_iteration ||
      std::memcmp(&a.beta, &b.beta, sizeof a.beta) != 0 || a.camera_json != b.camera_json ||
      !(a.bins == b.bins) || std::memcmp(&a.control_rate_hz, &b.control_rate_hz, 8) != 0 ||
      a.program_version != b.program_version || a.plan != b.plan)
    return "attributes";
  return "";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  alvinn::fuzz::one_input([&] {
    const auto path = alvinn::fuzz::input_file("in.h5", data, size);
    const Episode e = alvinn::datasets::read_episode_file(path);
    alvinn::fuzz::round_trip([&] {
      const auto h = alvinn::datasets::read_episode_header(path);
      if (h.steps != e.steps() || h.scenario != e.scenario || h.seed != e.seed)
        alvinn::fuzz::round_trip_failed("header and episode disagree");
      const auto again_path = alvinn::fuzz::scratch() / "round-trip.h5";
      alvinn::datasets::write_episode_file(again_path, e);
      const std::string d = difference(e, alvinn::datasets::read_episode_file(again_path));
      if (!d.empty()) alvinn::fuzz::round_trip_failed("episode " + d);
    });
  });
  return 0;
}
