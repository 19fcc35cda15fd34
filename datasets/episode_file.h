#pragma once
// Episode files: one HDF5 file per episode, readable with h5py and nothing of ours.
//
// Layout (format version kEpisodeFormatVersion), all datasets in the root group unless
// named with a group prefix; N = steps, B = bins, M = recovery views:
//   frames                 uint8   [N, rows, cols, channels]  (chunked, gzip)
//   time_s                 float64 [N]
//   expert_curvature_per_m float64 [N]     expert_bin int32 [N]
//   driver_curvature_per_m float64 [N]     driver_is_expert uint8 [N]
//   driver_output          float32 [N, B]  (optional)
//   pose_x_m, pose_y_m, pose_heading_rad, pose_speed_mps          float64 [N]
//   lateral_offset_m, heading_error_rad float64 [N]   intervention uint8 [N]
//   infractions uint8 [N]  (optional: bits kInfraction* of datasets/episode.h)
//   commands    uint8 [N]  (route command per step: 0 follow-lane, 1 left, 2 right,
//                           3 straight, 4/5 change lane left/right (since issue 16's
//                           lane-change commands); kCommand* of datasets/episode.h. Written by every
//                           recorder since 2026-12-22; a file without it is all follow-lane)
//   recovery/{frames [M,rows,cols,C] u8, expert_curvature_per_m f64, expert_bin i32,
//             shift_m f64, yaw_rad f64, source_step i32}          (optional group)
//   map/{points_xy_m f64 [P,2], lane_offsets i32 [L+1], lane_widths_m f64 [L]} (optional)
//   traffic/{offsets i32 [N+1], boxes f64 [T,5]}                  (optional)
// Root attributes: format = "alvinn-episode", format_version (int32), scenario, seed
// (uint64), dagger_iteration (int32), beta, camera_json, bins_n, bins_kappa_max_per_m,
// bins_sigma_bins, bins_warp_knee_per_m (optional, only for warped bins: BinLayout's asinh
// knee [1/m]; absent = uniform), control_rate_hz, program_version, plan (optional: what the
// episode was recorded for, Episode::plan), driver (optional: who drove, in words, Episode::driver). Strings are variable-length UTF-8.

#include <filesystem>
#include <string>

#include "datasets/episode.h"

namespace alvinn::datasets {

// Version of the layout above; files of any other version are rejected on read.
inline constexpr int kEpisodeFormatVersion = 1;
// Value of the root attribute "format" that marks our episode files.
inline constexpr const char* kEpisodeFormatName = "alvinn-episode";

// Writes `episode` to `path` atomically (common/text_file.h: into its temporary, flushed and
// fsynced, then renamed over `path` and the directory fsynced), so `path` is either absent, the old file
// or the complete new file. Throws alvinn::Error(path, problem) for an invalid episode or
// any I/O failure; the temporary is removed on failure.
void write_episode_file(const std::filesystem::path& path, const Episode& episode);

// Reads and fully validates an episode file (format name and version, required datasets,
// dtypes, shapes, consistent lengths). Throws alvinn::Error(path, problem) naming every
// problem found for foreign, corrupt, truncated or other-version files.
Episode read_episode_file(const std::filesystem::path& path);

// Attributes and step count only (no frames), with the same checks of format and
// version; for manifests and listings. Throws like read_episode_file.
struct EpisodeHeader {
  size_t steps = 0;
  std::string scenario;
  uint64_t seed = 0;
  int32_t dagger_iteration = 0;
  double beta = 1.0;
  BinLayout bins;
  double control_rate_hz = 10.0;
  std::string plan;  // "" when the file has none
};
EpisodeHeader read_episode_header(const std::filesystem::path& path);

}  // namespace alvinn::datasets
