#pragma once
// render::Scene: the plain data the rasteriser draws. Knows nothing of SUMO: drive/ fills
// it from the simulated world. Coordinates are a right-handed world frame in metres with
// the ground at z = 0, x/y horizontal, z up; headings in radians counter-clockwise from +x.
// Colours are linear RGB in [0, 1].

#include <array>
#include <vector>

#include "render/mesh.h"

namespace alvinn::render {

// A point on the ground plane [m].
struct Point2 {
  double x = 0;  // [m]
  double y = 0;  // [m]
};

using Rgb = std::array<float, 3>;  // linear RGB, each in [0, 1]

// A strip of road surface: a centre polyline swept to a constant width (one SUMO lane).
struct RoadStrip {
  std::vector<Point2> centre;  // at least 2 points [m]
  double width_m = 3.2;        // [m]
};

// A filled ground polygon (a junction's outline); any simple polygon, either winding.
struct GroundPolygon {
  std::vector<Point2> outline;  // at least 3 points [m]
};

// How a lane marking is painted.
enum class MarkingKind {
  kSolid,   // continuous edge line
  kDashed,  // lane separator: dash_m painted, gap_m blank
  kCentre,  // centre line of a two-way road (continuous, its own colour)
};

// A painted line along a polyline.
struct Marking {
  std::vector<Point2> line;  // at least 2 points [m]
  MarkingKind kind = MarkingKind::kSolid;
  double width_m = 0.15;  // [m]
  double dash_m = 3.0;    // painted length of a dash [m] (kDashed only)
  double gap_m = 6.0;     // blank length between dashes [m] (kDashed only)
};

// One vehicle to draw: a mesh of the scene, scaled to its box, at a pose on the ground.
struct VehicleInstance {
  int mesh = 0;                                          // index into Scene::meshes
  double x = 0, y = 0;                                   // centre of the vehicle's footprint [m]
  double heading_rad = 0;                                // [rad], counter-clockwise from +x
  double length_m = 4.5, width_m = 1.8, height_m = 1.5;  // box the mesh is scaled to [m]
  Rgb colour{0.6f, 0.6f, 0.6f};
};

// Base colours of the world before appearance randomisation.
struct Palette {
  Rgb sky{0.62f, 0.74f, 0.90f};
  Rgb grass{0.28f, 0.42f, 0.20f};
  Rgb road{0.22f, 0.22f, 0.23f};
  Rgb junction{0.24f, 0.24f, 0.25f};
  Rgb marking{0.92f, 0.92f, 0.90f};
  Rgb centre_marking{0.95f, 0.80f, 0.20f};
};

// Everything static a frame needs (road, markings, ground, sky, meshes) plus the vehicles
// of the current instant. The static part is uploaded once by Renderer::set_scene; the
// vehicles are passed per frame.
struct Scene {
  std::vector<RoadStrip> roads;
  std::vector<GroundPolygon> junctions;
  std::vector<Marking> markings;
  std::vector<Mesh> meshes;     // index 0 is conventionally the built-in car
  Point2 min, max;              // bounds of the road geometry [m]; grass extends beyond
  double grass_margin_m = 500;  // grass reaches this far past the bounds [m]
  Palette palette;
};

}  // namespace alvinn::render
