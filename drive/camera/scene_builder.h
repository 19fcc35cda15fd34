#pragma once
// Converts the SUMO world (drive::RoadNetwork, drive::VehicleState) into the plain
// render::Scene: road surfaces from lane shapes and widths, junction polygons, lane
// markings (solid edges, dashed separators, centre lines on two-way roads, stop lines at
// traffic lights and give-way lines where a lane yields) and vehicle
// instances with meshes. The static part is built once; vehicles are converted per step.

#include <string>
#include <unordered_map>
#include <vector>

#include "drive/world/world_types.h"
#include "render/mesh.h"
#include "render/scene.h"

namespace alvinn::drive {

// How the network is painted and which meshes draw which SUMO vehicle types.
struct SceneOptions {
  double marking_width_m = 0.15;   // [m] painted line width
  double edge_inset_m = 0.15;      // [m] edge lines sit this far inside the road border
  double dash_m = 3.0;             // [m] dash length of lane separators
  double gap_m = 6.0;              // [m] gap between dashes
  double stop_line_width_m = 0.4;  // [m] stop and give-way lines across a lane's end
  // SUMO vehicle type id → mesh file (read with assimp, x forward / z up unless y_up).
  // Types not listed use the built-in car.
  std::unordered_map<std::string, std::string> type_meshes;
  bool meshes_y_up = false;  // the files above are y-up (glTF convention)
};

// Builds render scenes from one road network. Holds the loaded meshes.
class SceneBuilder {
 public:
  // Loads the built-in car and every mesh of `options`; throws alvinn::Error naming a
  // mesh file that is missing or corrupt.
  explicit SceneBuilder(const SceneOptions& options = {});

  // The static scene of `network`: roads (junction-internal lanes included, so junctions
  // are paved), junction polygons, markings on non-internal edges, and the meshes.
  render::Scene build_static(const RoadNetwork& network) const;

  // Converts `traffic` into `out` (resized; reuses its storage, so steady-state calls do
  // not allocate once `out` has grown to the traffic size).
  void vehicles(const std::vector<VehicleState>& traffic,
                std::vector<render::VehicleInstance>& out) const;

 private:
  SceneOptions options_;
  std::vector<render::Mesh> meshes_;  // [0] is the built-in car
  std::unordered_map<std::string, int> type_to_mesh_;
};

// SUMO's packed colour 0xAABBGGRR as linear RGB in [0, 1].
render::Rgb decode_rgba(unsigned rgba);

}  // namespace alvinn::drive
