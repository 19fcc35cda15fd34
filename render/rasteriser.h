#pragma once
// The GL side of rendering: uploads a Scene's static geometry into display lists of its
// own OSMesa context once, then draws perspective or top-down views of it with vehicles.
// Only this file and context.cpp touch OpenGL. One Rasteriser per thread.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "render/appearance.h"
#include "render/camera.h"
#include "render/context.h"
#include "render/scene.h"
#include "render/tessellate.h"

namespace alvinn::render {

// Draws into an RGBA8 buffer of width_px × height_px (rows top-down) owned by its context.
class Rasteriser {
 public:
  // Creates the OSMesa context; throws alvinn::Error when it cannot be made.
  Rasteriser(int width_px, int height_px);
  ~Rasteriser();
  Rasteriser(const Rasteriser&) = delete;
  Rasteriser& operator=(const Rasteriser&) = delete;

  // Replaces the static scene (ground, markings, meshes) under `appearance`: tessellates
  // and uploads once; later draws only move the view and the vehicles.
  void set_scene(const Scene& scene, const Appearance& appearance);

  // Perspective view from `pose` with the optics of `config` (its rows/cols/supersample
  // are ignored: the buffer size is the context's). Vehicles whose mesh index is not in
  // the scene are drawn with mesh 0. Does not allocate.
  void draw_perspective(const CameraPose& pose, const CameraConfig& config,
                        std::span<const VehicleInstance> vehicles);

  // Orthographic top-down view centred on `centre`, `width_m` across, north (+y) up.
  void draw_top_down(const Point2& centre, double width_m,
                     std::span<const VehicleInstance> vehicles);

  // The last frame, RGBA8, rows top-down; complete when a draw call returns.
  const std::uint8_t* rgba() const { return context_.rgba(); }
  int width() const { return context_.width(); }
  int height() const { return context_.height(); }
  const GlContext& context() const { return context_; }
  // Number of static triangles uploaded, and of tiles.
  long ground_triangles() const { return ground_triangles_; }

 private:
  void release_lists();
  void draw_ground(const Point2& eye, const Point2& forward, double cos_half_wedge, double range_m,
                   bool cull);
  void draw_vehicles(const Point2& eye, const Point2& forward, double cos_half_wedge,
                     double range_m, bool cull, std::span<const VehicleInstance> vehicles);

  GlContext context_;
  GroundGeometry ground_;
  unsigned ground_lists_ = 0;  // tiles*kLayerCount consecutive lists
  unsigned grass_list_ = 0;
  // Vehicles are transformed and lit on the CPU into one vertex array per frame: one draw
  // call instead of one per car, which llvmpipe makes expensive.
  std::vector<Mesh> meshes_;
  Mesh far_box_;  // level of detail for distant cars: the unit box without its floor
  std::vector<float> car_xyz_, car_rgb_;  // 3 floats per vertex, reused every frame
  long ground_triangles_ = 0;
};

}  // namespace alvinn::render
