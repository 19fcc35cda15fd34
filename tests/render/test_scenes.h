#pragma once
// Small hand-made scenes shared by the render tests: a two-way road that runs straight
// and then curves left or right, with edge lines and a centre line.

#include <cmath>
#include <cstdint>
#include <vector>

#include "render/mesh.h"
#include "render/scene.h"

namespace alvinn::render::testing {

// Centre line of a road: straight along +x from x = -20 to 0, then an arc of radius_m
// turning left (sign = +1), right (sign = -1) or straight on (sign = 0) for 150 m.
inline std::vector<Point2> road_line(int sign, double radius_m = 40) {
  std::vector<Point2> line;
  for (int i = 0; i <= 4; ++i) line.push_back({-20.0 + 5.0 * i, 0.0});
  for (int i = 1; i <= 60; ++i) {
    const double s = 2.5 * i;  // arc length [m]
    if (sign == 0) {
      line.push_back({s, 0.0});
    } else {
      const double t = s / radius_m;
      line.push_back({radius_m * std::sin(t), sign * radius_m * (1 - std::cos(t))});
    }
  }
  return line;
}

// Offsets a polyline by `d` metres to its left.
inline std::vector<Point2> offset(const std::vector<Point2>& line, double d) {
  std::vector<Point2> out;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < line.size() ? i + 1 : i;
    const double dx = line[b].x - line[a].x, dy = line[b].y - line[a].y;
    const double len = std::hypot(dx, dy);
    out.push_back({line[i].x - d * dy / len, line[i].y + d * dx / len});
  }
  return out;
}

// A two-lane two-way road (3.5 m lanes) along road_line(sign) with solid edges and a
// centre line; the ego lane is the right one, its centre 1.75 m right of road_line.
inline Scene road_scene(int sign) {
  Scene scene;
  const auto centre = road_line(sign);
  scene.roads.push_back({offset(centre, -1.75), 3.5});
  scene.roads.push_back({offset(centre, 1.75), 3.5});
  scene.markings.push_back({offset(centre, -3.4), MarkingKind::kSolid, 0.15});
  scene.markings.push_back({offset(centre, 3.4), MarkingKind::kSolid, 0.15});
  scene.markings.push_back({centre, MarkingKind::kCentre, 0.15});
  scene.junctions.push_back({{{-30, -5}, {-20, -5}, {-20, 5}, {-30, 5}}});
  scene.meshes.push_back(builtin_car_mesh());
  scene.min = {-30, -160};
  scene.max = {160, 160};
  return scene;
}

// A car 15 m ahead of the ego in its lane (ego at (0, -1.75) heading +x).
inline VehicleInstance car_ahead(double distance_m = 15) {
  VehicleInstance v;
  v.x = distance_m;
  v.y = -1.75;
  v.colour = {0.8f, 0.1f, 0.1f};
  return v;
}

// Mean absolute difference of two equally sized byte images.
inline double mean_abs_diff(const std::vector<std::uint8_t>& a,
                            const std::vector<std::uint8_t>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return a.empty() ? 0 : sum / a.size();
}

}  // namespace alvinn::render::testing
