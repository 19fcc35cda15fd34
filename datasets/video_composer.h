#pragma once
// Composes one video frame per episode step (OpenCV, BGR): the camera view enlarged with
// nearest-neighbour; under it ALVINN's output display (the driver's bin activations as
// bars, the expert's target hump, both steering values marked); a bird's-eye map (lanes,
// ego trail, other vehicles, intervention markers); a HUD strip; a red flash at
// interventions. Layout at scale s (default 8) for a 30x32 episode:
//
//   +-------------------------+--------------+
//   | HUD (text)                             |  hud_height
//   +-------------------------+--------------+
//   | camera 32s x 30s        |  map panel   |
//   +-------------------------+  (square)    |
//   | output display          |              |
//   +-------------------------+--------------+
//
// Both dimensions are even (H.264 needs it). A composer is bound to one episode and
// reuses its buffers: compose() does not allocate after the first call.

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>

#include "datasets/episode.h"

namespace alvinn::datasets {

// Which panels to draw and how big.
struct VideoLayout {
  int scale = 8;          // enlargement of the camera view [output px per camera px], 1..40
  bool show_bins = true;  // ALVINN's output display under the view
  bool show_map = true;   // bird's-eye map panel
  bool show_hud = true;   // text strip on top
};

// Draws the frames of one episode. Holds a reference to `episode`, which must outlive it.
// The HUD's second line names the run: Episode::driver when the file has it ("expert",
// "model NAME.alv", "DAgger it N  beta B  model NAME.alv"), else (older files) the DAgger
// iteration and beta.
std::string hud_run_label(const Episode& e);
// The route command of `step` as the HUD's second line shows it ("  cmd LEFT"; follow-lane in
// lower case so that the turns stand out); "" when the episode recorded no commands.
std::string hud_command(const Episode& e, size_t step);

// The HUD's third line when the episode recorded its infractions: the counts up to `step`
// and the names of those of the last half second ("" when it recorded none).
std::string hud_infractions(const Episode& e, size_t step);

class VideoComposer {
 public:
  // Precomputes the layout and the static map. Throws alvinn::Error for a scale outside
  // 1..40 or an episode whose problems() are not empty.
  VideoComposer(const Episode& episode, const VideoLayout& layout);

  // Output frame size [px] (even width and height).
  cv::Size size() const { return size_; }

  // Draws step `step` (< episode.steps()) into `out` (CV_8UC3, reallocated only when its
  // size or type differ). `saliency`, when not null, is rows x cols floats in [0, 1]
  // blended over the camera view as a heat map. Steps are cheapest in increasing order
  // (the trail is drawn incrementally).
  void compose(size_t step, cv::Mat& out, const float* saliency = nullptr);

 private:
  void draw_camera(size_t step, cv::Mat& roi, const float* saliency);
  void draw_bins(size_t step, cv::Mat& roi);
  void draw_map(size_t step, cv::Mat& roi);
  void draw_hud(size_t step, cv::Mat& roi);
  void prepare_map();
  cv::Point2f to_map(double x_m, double y_m) const;

  const Episode& e_;
  VideoLayout layout_;
  cv::Size size_;
  cv::Rect hud_rect_, camera_rect_, bins_rect_, map_rect_;
  // Map transform: pixel = (x - x0) * px_per_m, (y1 - y) * px_per_m (north up).
  double map_x0_ = 0, map_y1_ = 0, map_px_per_m_ = 1;
  cv::Mat map_static_;  // lanes only
  cv::Mat map_trail_;   // lanes + trail and intervention markers up to trail_upto_
  size_t trail_upto_ = 0;
  cv::Mat small_, small_bgr_, heat_small_, heat_u8_, heat_bgr_, heat_big_;
};

// Centre of mass of `activations` (n values) over the bins within 2 of the peak, as a bin
// position in [0, n-1]; ALVINN's decoding, used to mark the network's own choice.
double decode_bin_position(const float* activations, int n);

// Curvature [1/m] <-> bin position in [0, n-1] for a layout (bin 0 = -kappa_max).
double curvature_to_bin_position(double curvature_per_m, const BinLayout& bins);

}  // namespace alvinn::datasets
