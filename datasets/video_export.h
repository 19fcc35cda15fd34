#pragma once
// Video export of episodes: H.264 MP4 (fourcc avc1: libx264 through FFmpeg directly, see
// h264_writer.h; other fourccs through OpenCV's FFmpeg backend), PNG sequences and contact
// sheets, all composed by VideoComposer. Every output is written
// under a temporary name and renamed at the end, so a failure never leaves a partial file
// under the final name.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "datasets/episode.h"
#include "datasets/video_composer.h"

namespace alvinn::datasets {

// Fills `heat` (rows x cols floats in [0, 1], pre-sized) for `step` of `episode`, or
// returns false for no overlay. Computed by the caller (e.g. with the network: gradient
// or occlusion saliency); datasets knows nothing of networks.
using SaliencyFn =
    std::function<bool(const Episode& episode, size_t step, std::vector<float>& heat)>;

// What to export.
struct VideoOptions {
  VideoLayout layout;
  double speed = 1.0;                // playback speed-up: fps = control_rate_hz x speed
  size_t from = 0;                   // first step
  size_t to = SIZE_MAX;              // one past the last step (clamped to the episode)
  std::string fourcc = "avc1";       // H.264; "mp4v" or "FFV1" (.mkv) also work (OpenCV)
  std::string preset = "ultrafast";  // x264 preset of avc1 (OpenCV 4.6 forces "medium")
  bool compose_ahead = true;         // compose on a second thread while encoding
  SaliencyFn saliency;               // optional heat map per step
};

// What was written.
struct VideoStats {
  size_t frames = 0;
  cv::Size size;   // [px]
  double fps = 0;  // [frames/s]
};

// Writes the steps [from, to) of `episode` as a video to `out` (the container follows
// its extension, .mp4 by default). With `compare`, the two episodes are shown side by
// side (they must share scenario, seed and frame geometry; the shorter one sets the
// length). Throws alvinn::Error(out, problem) for a bad range or options, an unwritable
// folder or an encoder failure; nothing is left under `out` then.
VideoStats export_video(const Episode& episode, const std::filesystem::path& out,
                        const VideoOptions& options, const Episode* compare = nullptr);

// Writes the composed steps [from, to) as DIR/frame_NNNNNN.png (NNNNNN = step index),
// creating DIR. Every frame's file is claimed (claim_output_file) before anything is
// written: one that is not a PNG is refused, and then nothing is written. Returns the
// number of files. Throws alvinn::Error(dir, problem) listing every refused file.
size_t export_png_sequence(const Episode& episode, const std::filesystem::path& dir,
                           const VideoOptions& options, const Episode* compare = nullptr);

class FrameSource;

// Claims every frame file export_png_sequence would write from `source` into `dir`
// (claim_output_file; the folder is made), so that a caller with other outputs can refuse
// before any of them is written. Throws alvinn::Error(dir, every refused file).
void claim_png_sequence(const FrameSource& source, const std::filesystem::path& dir);

// Writes every `every`-th composed step of [from, to) tiled `columns` wide into one PNG,
// each tile scaled by `tile_scale` (INTER_AREA). Throws alvinn::Error(out, problem).
cv::Size export_contact_sheet(const Episode& episode, const std::filesystem::path& out,
                              const VideoOptions& options, size_t every, int columns = 6,
                              double tile_scale = 0.5);

// Composes frames of one episode or of two side by side (the building block of the
// exports above; also for tests and `alvinn drive --video`).
class FrameSource {
 public:
  // Throws alvinn::Error when the episodes cannot be composed or compared.
  FrameSource(const Episode& episode, const VideoOptions& options,
              const Episode* compare = nullptr);
  // Output size [px].
  cv::Size size() const { return size_; }
  // Steps [first(), last()) that can be composed under the options' range.
  size_t first() const { return first_; }
  size_t last() const { return last_; }
  // Composes step `step` into `out` (reused, CV_8UC3).
  void compose(size_t step, cv::Mat& out);

 private:
  const Episode& a_;
  const Episode* b_;
  VideoOptions options_;
  VideoComposer ca_;
  std::unique_ptr<VideoComposer> cb_;
  cv::Size size_;
  size_t first_ = 0, last_ = 0;
  std::vector<float> heat_;
};

}  // namespace alvinn::datasets
