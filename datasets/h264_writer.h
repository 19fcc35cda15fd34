#pragma once
// H.264 video files written straight through FFmpeg (libavformat + libavcodec's libx264
// encoder + libswscale); the only file of the project that touches those libraries.
// It exists because OpenCV 4.6's VideoWriter opens the encoder with no options at all
// (OPENCV_FFMPEG_WRITER_OPTIONS only reaches its hardware-acceleration lookup), so x264
// always runs at its "medium" preset (~7 CPU ms per frame at the default layout, see
// docs/BENCHMARKS.md); here the preset is a setting. Same colour path as OpenCV's writer (BGR24 ->
// yuv420p with swscale), same codec tag (avc1 in .mp4).

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace alvinn::datasets {

// Encoder settings (libx264's own names).
struct H264Settings {
  std::string preset = "ultrafast";  // ultrafast, superfast, veryfast, faster, fast, medium, ...
  int crf = 23;                      // constant rate factor: 0 lossless .. 51 worst
};

// Writes BGR frames of one size as H.264 into a file whose container follows its extension
// (.mp4, .mkv, .mov). Owns every FFmpeg object; not copyable.
class H264Writer {
 public:
  // Opens `path` for frames of `size` [px] (even width and height) at `fps` [frames/s].
  // Throws alvinn::Error(path, problem) for an unknown container, a bad preset or crf, a
  // missing libx264 or an unwritable file.
  H264Writer(const std::filesystem::path& path, cv::Size size, double fps,
             const H264Settings& settings);
  // Frees everything; a file not finished by close() is left incomplete (callers write to
  // a temporary name).
  ~H264Writer();
  H264Writer(const H264Writer&) = delete;
  H264Writer& operator=(const H264Writer&) = delete;

  // Encodes one frame (CV_8UC3 BGR of the opened size, checked). Throws alvinn::Error on an
  // encoder or write failure.
  void write(const cv::Mat& bgr);
  // Flushes the encoder's delayed frames and writes the container trailer. Throws
  // alvinn::Error on failure.
  void close();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace alvinn::datasets
