#pragma once
// Triangulation of simple ground polygons (junction outlines) by ear clipping.

#include <array>
#include <vector>

#include "render/scene.h"

namespace alvinn::render {

// Splits a simple polygon (either winding; a repeated closing point is ignored) into
// triangles given as index triples into `outline`, counter-clockwise. Degenerate or
// self-intersecting leftovers are closed with a fan, so the result always covers the
// polygon's vertices. Fewer than 3 distinct points give no triangles.
std::vector<std::array<int, 3>> triangulate(const std::vector<Point2>& outline);

}  // namespace alvinn::render
