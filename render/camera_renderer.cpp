#include "render/camera_renderer.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "render/rasteriser.h"

namespace alvinn::render {

struct CameraRenderer::Buffers {
  cv::Mat one_channel;  // supersampled gray or blue, before area averaging
  cv::Mat rgb;          // supersampled RGB, before area averaging
};

CameraRenderer::CameraRenderer(const CameraConfig& config)
    : config_(config), buffers_(std::make_unique<Buffers>()) {
  validate(config_, "camera");
  const int w = config_.cols * config_.supersample, h = config_.rows * config_.supersample;
  raster_ = std::make_unique<Rasteriser>(w, h);
  buffers_->one_channel.create(h, w, CV_8UC1);
  buffers_->rgb.create(h, w, CV_8UC3);
}

CameraRenderer::~CameraRenderer() = default;

void CameraRenderer::set_scene(const Scene& scene, const Appearance& appearance) {
  appearance_ = appearance;
  raster_->set_scene(scene, appearance);
}

std::size_t CameraRenderer::frame_bytes() const {
  return static_cast<std::size_t>(config_.rows) * config_.cols * channels(config_.colour);
}

const std::uint8_t* CameraRenderer::supersampled_rgba() const { return raster_->rgba(); }

void CameraRenderer::render(double x, double y, double heading_rad,
                            std::span<const VehicleInstance> vehicles,
                            std::span<std::uint8_t> out) {
  render_pose(mount(config_, x, y, heading_rad, appearance_.camera_height_offset_m,
                    appearance_.camera_pitch_offset_rad),
              vehicles, out);
}

void CameraRenderer::render_pose(const CameraPose& pose, std::span<const VehicleInstance> vehicles,
                                 std::span<std::uint8_t> out) {
  ALVINN_CHECK(out.size() == frame_bytes());
  raster_->draw_perspective(pose, config_, vehicles);
  const cv::Mat rgba(raster_->height(), raster_->width(), CV_8UC4,
                     const_cast<std::uint8_t*>(raster_->rgba()));
  const int type = config_.colour == ColourMode::kRgb ? CV_8UC3 : CV_8UC1;
  cv::Mat dst(config_.rows, config_.cols, type, out.data());
  const cv::Size size(config_.cols, config_.rows);
  // Convert at full resolution, then area-average: INTER_AREA with an integer factor is
  // the exact box mean of each s×s block. dst wraps `out`, so nothing is allocated.
  switch (config_.colour) {
    case ColourMode::kGray:
      cv::cvtColor(rgba, buffers_->one_channel, cv::COLOR_RGBA2GRAY);
      cv::resize(buffers_->one_channel, dst, size, 0, 0, cv::INTER_AREA);
      break;
    case ColourMode::kBlue:
      cv::extractChannel(rgba, buffers_->one_channel, 2);
      cv::resize(buffers_->one_channel, dst, size, 0, 0, cv::INTER_AREA);
      break;
    case ColourMode::kRgb:
      cv::cvtColor(rgba, buffers_->rgb, cv::COLOR_RGBA2RGB);
      cv::resize(buffers_->rgb, dst, size, 0, 0, cv::INTER_AREA);
      break;
  }
  ALVINN_CHECK(dst.data == out.data());
}

BirdsEyeRenderer::BirdsEyeRenderer(int width_px, int height_px)
    : raster_(std::make_unique<Rasteriser>(width_px, height_px)) {}

BirdsEyeRenderer::~BirdsEyeRenderer() = default;

void BirdsEyeRenderer::set_scene(const Scene& scene, const Appearance& appearance) {
  raster_->set_scene(scene, appearance);
}

int BirdsEyeRenderer::width() const { return raster_->width(); }
int BirdsEyeRenderer::height() const { return raster_->height(); }

void BirdsEyeRenderer::render(const Point2& centre, double width_m,
                              std::span<const VehicleInstance> vehicles,
                              std::span<std::uint8_t> out_rgb) {
  ALVINN_CHECK(out_rgb.size() == static_cast<std::size_t>(width()) * height() * 3);
  raster_->draw_top_down(centre, width_m, vehicles);
  const cv::Mat rgba(height(), width(), CV_8UC4, const_cast<std::uint8_t*>(raster_->rgba()));
  cv::Mat dst(height(), width(), CV_8UC3, out_rgb.data());
  cv::cvtColor(rgba, dst, cv::COLOR_RGBA2RGB);
}

}  // namespace alvinn::render
