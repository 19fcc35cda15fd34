#pragma once
// The ego camera: renders a Scene from a car's pose at the supersampled size and
// area-averages it down to the configured retina (30x32 grayscale by default).

#include <cstdint>
#include <memory>
#include <span>

#include "render/appearance.h"
#include "render/camera.h"
#include "render/scene.h"

namespace alvinn::render {

class Rasteriser;

// One camera with its own OSMesa context: one per thread. Owns all its buffers, so
// render() does not allocate.
class CameraRenderer {
 public:
  // Validates `config` (alvinn::Error listing every problem) and creates the context at
  // (rows*supersample) × (cols*supersample); throws alvinn::Error if it cannot be made.
  explicit CameraRenderer(const CameraConfig& config);
  ~CameraRenderer();
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;

  // Uploads the static part of `scene` under `appearance` (which also jitters the mount).
  void set_scene(const Scene& scene, const Appearance& appearance = {});

  // Renders the view of a car at reference point (x, y) [m] with heading [rad] among
  // `vehicles` into `out`, which must hold frame_bytes() bytes (rows × cols × channels,
  // row 0 at the top). Precondition: set_scene was called.
  void render(double x, double y, double heading_rad, std::span<const VehicleInstance> vehicles,
              std::span<std::uint8_t> out);

  // Same, from an explicit lens pose (ignores the mount and the appearance jitter).
  void render_pose(const CameraPose& pose, std::span<const VehicleInstance> vehicles,
                   std::span<std::uint8_t> out);

  const CameraConfig& config() const { return config_; }
  // rows * cols * channels.
  std::size_t frame_bytes() const;
  // The supersampled RGBA8 image of the last render (rows*s × cols*s × 4, top-down).
  const std::uint8_t* supersampled_rgba() const;

 private:
  struct Buffers;
  CameraConfig config_;
  Appearance appearance_;
  std::unique_ptr<Rasteriser> raster_;
  std::unique_ptr<Buffers> buffers_;
};

// A bird's-eye (orthographic, north-up) view of a Scene, RGB, for people to look at.
class BirdsEyeRenderer {
 public:
  // Creates a width_px × height_px context; throws alvinn::Error if it cannot be made.
  BirdsEyeRenderer(int width_px, int height_px);
  ~BirdsEyeRenderer();
  BirdsEyeRenderer(const BirdsEyeRenderer&) = delete;
  BirdsEyeRenderer& operator=(const BirdsEyeRenderer&) = delete;

  // Uploads the static part of `scene`.
  void set_scene(const Scene& scene, const Appearance& appearance = {});

  // Renders `width_m` metres across centred on `centre` into `out_rgb` (height × width × 3,
  // rows top-down, north up).
  void render(const Point2& centre, double width_m, std::span<const VehicleInstance> vehicles,
              std::span<std::uint8_t> out_rgb);

  int width() const;
  int height() const;

 private:
  std::unique_ptr<Rasteriser> raster_;
};

}  // namespace alvinn::render
