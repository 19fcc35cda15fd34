#pragma once
// One recorded episode as plain data (structure of arrays), the unit of a dataset.
// Layout conventions, written once here:
// - frames are N x rows x cols x channels uint8, row-major, row 0 at the top (default
//   30 x 32 x 1, ALVINN's retina);
// - curvature is positive to the left [1/m]; poses are SUMO's metric x/y [m] with heading
//   [rad] counter-clockwise from +x;
// - every per-step vector has exactly steps() entries (validate() checks it).
// The file format (HDF5) that stores it is described in episode_file.h.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/steering_bins.h"

namespace alvinn::datasets {

// Bits of Episode::infractions.
inline constexpr uint8_t kInfractionCollision = 1;  // with a vehicle
inline constexpr uint8_t kInfractionRedLight = 2;
inline constexpr uint8_t kInfractionYield = 4;       // failure to yield
inline constexpr uint8_t kInfractionMissedTurn = 8;
inline constexpr uint8_t kInfractionOffRoad = 16;

// Route commands (conditional imitation learning): what the navigator said at each step,
// stored as uint8 codes in Episode::commands (drive/world/route_commands.h derives them).
inline constexpr uint8_t kCommandFollowLane = 0;
inline constexpr uint8_t kCommandLeft = 1;
inline constexpr uint8_t kCommandRight = 2;
inline constexpr uint8_t kCommandStraight = 3;
inline constexpr uint8_t kCommandChangeLeft = 4;   // a lane change to the left (issue 16)
inline constexpr uint8_t kCommandChangeRight = 5;  // a lane change to the right
inline constexpr int kCommandCount = 6;  // codes are 0 .. kCommandCount-1

// Largest |curvature| a label may have [1/m]: a 1 m radius, far tighter than any car turns
// (the expert's corrections stay below ~0.1). A label beyond it, or not finite, is corrupt.
inline constexpr double kMaxLabelCurvaturePerM = 1.0;
// Largest frame side [pixels] and channels an episode may have (the camera's retina is
// 30 x 32 x 1; models take at most 4096 x 4096 x 64).
inline constexpr int kMaxFrameSide = 4096;
inline constexpr int kMaxFrameChannels = 4;

// The values of one control step other than the frame (see Episode for the meaning).
struct Step {
  double time_s = 0;                  // simulation time [s]
  double expert_curvature_per_m = 0;  // the expert's label [1/m]
  int32_t expert_bin = 0;             // the expert's target bin (0..n-1)
  double driver_curvature_per_m = 0;  // what was actually applied [1/m]
  bool driver_is_expert = true;       // who drove this step (beta mixture)
  double x_m = 0, y_m = 0;            // ego pose [m] (SUMO metric coordinates)
  double heading_rad = 0;             // [rad], CCW from +x
  double speed_mps = 0;               // [m/s]
  double lateral_offset_m = 0;        // from the lane centre, positive to the left [m]
  double heading_error_rad = 0;       // ego heading minus lane heading [rad]
  bool intervention = false;          // the monitor reset the car at this step
  uint8_t command = kCommandFollowLane;  // the route command at this step (kCommand*)
};

// Optional extra views rendered from shifted/rotated poses at recorded steps (ALVINN's
// shifted images), each labelled by the expert from that pose.
struct RecoveryViews {
  std::vector<uint8_t> frames;                 // count x rows x cols x channels
  std::vector<double> expert_curvature_per_m;  // label from the shifted pose [1/m]
  std::vector<int32_t> expert_bin;             // target bin from the shifted pose
  std::vector<double> shift_m;                 // sideways shift, positive left [m]
  std::vector<double> yaw_rad;                 // added rotation, CCW [rad]
  std::vector<int32_t> source_step;            // index of the step it was rendered at

  // Number of views.
  size_t count() const { return expert_curvature_per_m.size(); }
};

// Optional road map so a video can draw the network without SUMO: lane centre lines as
// one flat point array; lane l uses points [lane_offsets[l], lane_offsets[l+1]).
struct RoadMap {
  std::vector<double> points_xy_m;    // 2 x P interleaved x, y [m]
  std::vector<int32_t> lane_offsets;  // lanes + 1 entries, first 0, last P (or empty)
  std::vector<double> lane_widths_m;  // one per lane [m]

  // Number of lanes.
  size_t lanes() const { return lane_widths_m.size(); }
};

// Optional other vehicles per step: step i owns boxes [offsets[i], offsets[i+1]).
struct TrafficBoxes {
  std::vector<int32_t> offsets;  // steps + 1 entries (or empty when not recorded)
  std::vector<double> boxes;     // 5 per box: x_m, y_m, heading_rad, length_m, width_m
};

// A whole episode. Owns all its data; copyable. Per-step vectors have steps() entries;
// driver_output is either empty or steps() x bins.count activations of the driving network.
struct Episode {
  int rows = 30, cols = 32, channels = 1;  // frame geometry

  std::vector<uint8_t> frames;  // steps x rows x cols x channels
  std::vector<double> time_s;
  std::vector<double> expert_curvature_per_m;
  std::vector<int32_t> expert_bin;
  std::vector<double> driver_curvature_per_m;
  std::vector<uint8_t> driver_is_expert;  // 1 = expert drove
  std::vector<float> driver_output;       // empty or steps x bins.count
  std::vector<double> x_m, y_m, heading_rad, speed_mps;
  std::vector<double> lateral_offset_m, heading_error_rad;
  std::vector<uint8_t> intervention;  // 1 = intervention at this step
  // Optional (empty = not recorded): per step, the infractions that began at it, as bits
  // kInfraction* (drive/episodes/episode_runner.h counts them).
  std::vector<uint8_t> infractions;
  // Per step, the route command (kCommand*); empty in files written before commands existed,
  // which means follow-lane at every step (command(i) says so).
  std::vector<uint8_t> commands;

  RecoveryViews recovery;  // optional (count 0 = none)
  RoadMap map;             // optional (0 lanes = none)
  TrafficBoxes traffic;    // optional (empty offsets = none)

  // Attributes.
  std::string scenario;            // scenario name or file
  uint64_t seed = 0;               // episode seed
  int32_t dagger_iteration = 0;    // 0 = expert data
  double beta = 1.0;               // probability that the expert drove a step
  std::string camera_json = "{}";  // camera settings as JSON text
  BinLayout bins;  // the layout the labels were made with (common/steering_bins.h)
  double control_rate_hz = 10.0;  // steps per simulated second
  std::string program_version;    // alvinn version that wrote it
  // What the episode was recorded for (drive/episodes/rollout.h: scenario, seed, length and
  // settings as text), so that a rerun can tell its own leftover file from another run's; ""
  // when not recorded for a plan (and in files written before it existed).
  std::string plan;
  // Who drove, in words, for the video's HUD: "expert", "model NAME.alv", or "DAgger it N
  // beta B model NAME.alv" (drive/episodes/episode_factory.h); "" in files written before it
  // existed (the HUD then shows the DAgger iteration and beta).
  std::string driver;

  // The route command of step i (kCommandFollowLane when the episode has none recorded).
  uint8_t command(size_t i) const { return commands.empty() ? kCommandFollowLane : commands[i]; }
  // Number of recorded steps.
  size_t steps() const { return time_s.size(); }
  // Bytes of one frame (rows x cols x channels).
  size_t frame_bytes() const { return size_t(rows) * cols * channels; }
  // Pointer to frame i (frame_bytes() bytes); i < steps().
  const uint8_t* frame(size_t i) const { return frames.data() + i * frame_bytes(); }
  // Appends one step; frame must hold frame_bytes() bytes and driver_output either
  // nothing or bins.count values (consistently over the episode, else validate() fails).
  void append(const Step& step, std::span<const uint8_t> frame,
              std::span<const float> driver_output = {});
  // The non-frame values of step i; i < steps().
  Step step(size_t i) const;
  // Every inconsistency (lengths, shapes, ranges: frame geometry, bins, labels finite and
  // within kMaxLabelCurvaturePerM, target bins), empty when the episode is sound.
  std::vector<std::string> problems() const;
};

}  // namespace alvinn::datasets
