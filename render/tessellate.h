#pragma once
// CPU side of the static scene: road strips, junction polygons and markings turned into
// coloured ground triangles, bucketed into square tiles so the rasteriser can skip what is
// out of range. Pure geometry, no GL: testable on its own.

#include <array>
#include <vector>

#include "render/appearance.h"
#include "render/scene.h"

namespace alvinn::render {

// Ground layers, drawn in this order (painter's algorithm on the flat ground).
enum GroundLayer { kJunctionLayer = 0, kRoadLayer = 1, kMarkingLayer = 2, kLayerCount = 3 };

// One ground vertex on z = 0 with its lit colour.
struct GroundVertex {
  float x, y;     // [m]
  float r, g, b;  // lit colour in [0, 1]
};

// The triangles (3 vertices each) of one tile, per layer, and the tile's bounds.
struct GroundTile {
  std::array<std::vector<GroundVertex>, kLayerCount> layers;
  Point2 min, max;  // bounds of the tile's vertices [m]
};

// The whole static ground: tiles plus the grass plane and the sky colour, all lit.
struct GroundGeometry {
  std::vector<GroundTile> tiles;
  Point2 grass_min, grass_max;  // [m]
  Rgb grass, sky;
  std::array<float, 3> light_dir;  // unit vector towards the sun
  float ambient = 0, diffuse = 0;  // light terms for the vehicles
};

// Tessellates the static part of `scene` under `appearance` into tiles of tile_m metres.
GroundGeometry tessellate(const Scene& scene, const Appearance& appearance, double tile_m = 50.0);

// Appends the triangles of `line` swept to half_width_m on each side (mitred joints,
// clamped at sharp corners) to `out` with colour `c`. Lines shorter than 1 cm add nothing.
void append_strip(const std::vector<Point2>& line, double half_width_m, const Rgb& c,
                  std::vector<GroundVertex>& out);

// `line` shifted `left_m` metres to its left (negative: right), with mitred joints clamped
// at sharp corners. Points closer than 1 cm are merged; fewer than 2 points give {}.
std::vector<Point2> offset_line(const std::vector<Point2>& line, double left_m);

// The painted pieces of a marking: the whole line for solid kinds, dashes for kDashed,
// minus worn chunks (about 1 m each, dropped with probability `wear` using `rng_seed`).
std::vector<std::vector<Point2>> marking_pieces(const Marking& marking, double wear,
                                                std::uint64_t rng_seed);

}  // namespace alvinn::render
