#pragma once
// The ego camera wired into the episode loop: a drive::FrameSource that turns the World
// into a render::Scene (static part once per road network, traffic every call) and
// renders the view from the ego's pose.

#include <vector>

#include "drive/camera/observation.h"
#include "drive/camera/scene_builder.h"
#include "render/appearance.h"
#include "render/camera.h"
#include "render/camera_renderer.h"

namespace alvinn::drive {

// Renders frames of the configured camera (30x32 gray by default) mounted relative to the
// ego's rear-axle pose. Owns one OSMesa context: one per thread / worker process.
class CameraSource : public FrameSource {
 public:
  // Validates the camera and loads the meshes; throws alvinn::Error on a bad camera, a
  // missing or corrupt mesh, or a GL context that cannot be made.
  explicit CameraSource(const render::CameraConfig& camera = {}, const SceneOptions& scene = {},
                        const render::Appearance& appearance = {});

  // Renders what the camera on a car at `ego` sees in `world`; `out` is resized to
  // rows × cols × channels once and reused. The static scene is (re)built whenever the
  // world's road network changes.
  void render(const World& world, const EgoPose& ego, Frame& out) override;

  // Same from explicit network and traffic (no World needed: tests, replays).
  void render(const RoadNetwork& network, const std::vector<VehicleState>& traffic,
              const EgoPose& ego, Frame& out);

  // Switches the appearance (e.g. per episode); takes effect at the next render.
  void set_appearance(const render::Appearance& appearance);

  const render::CameraConfig& camera() const { return renderer_.config(); }
  // The render scene of the last network (static part), for other views of it.
  const render::Scene& scene() const { return scene_; }

 private:
  void ensure_scene(const RoadNetwork& network);

  SceneBuilder builder_;
  render::CameraRenderer renderer_;
  render::Appearance appearance_;
  render::Scene scene_;
  const RoadNetwork* network_ = nullptr;  // identity of the network scene_ was built from
  std::size_t network_lanes_ = 0;
  bool dirty_ = true;
  std::vector<render::VehicleInstance> vehicles_;
};

}  // namespace alvinn::drive
