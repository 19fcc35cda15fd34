#include "drive/camera/camera_source.h"

#include "drive/world/world.h"

namespace alvinn::drive {

CameraSource::CameraSource(const render::CameraConfig& camera, const SceneOptions& scene,
                           const render::Appearance& appearance)
    : builder_(scene), renderer_(camera), appearance_(appearance) {}

void CameraSource::set_appearance(const render::Appearance& appearance) {
  appearance_ = appearance;
  dirty_ = true;
}

void CameraSource::ensure_scene(const RoadNetwork& network) {
  if (!dirty_ && network_ == &network && network_lanes_ == network.lanes.size()) return;
  scene_ = builder_.build_static(network);
  renderer_.set_scene(scene_, appearance_);
  network_ = &network;
  network_lanes_ = network.lanes.size();
  dirty_ = false;
}

void CameraSource::render(const World& world, const EgoPose& ego, Frame& out) {
  render(world.road_network(), world.vehicles(), ego, out);
}

void CameraSource::render(const RoadNetwork& network, const std::vector<VehicleState>& traffic,
                          const EgoPose& ego, Frame& out) {
  ensure_scene(network);
  builder_.vehicles(traffic, vehicles_);
  const auto& c = renderer_.config();
  out.rows = c.rows;
  out.cols = c.cols;
  out.channels = render::channels(c.colour);
  out.pixels.resize(renderer_.frame_bytes());
  renderer_.render(ego.x, ego.y, ego.heading_rad, vehicles_, out.pixels);
}

}  // namespace alvinn::drive
