#include "render/tessellate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "render/triangulate.h"

namespace alvinn::render {

namespace {

constexpr double kMinSegment_m = 0.01;
constexpr double kMaxMiter = 3.0;     // mitre length limit, in half-widths
constexpr double kWearChunk_m = 1.0;  // marking wear removes pieces of about this length

std::vector<Point2> dedup(const std::vector<Point2>& line) {
  std::vector<Point2> out;
  out.reserve(line.size());
  for (const auto& p : line) {
    if (!out.empty() && std::hypot(p.x - out.back().x, p.y - out.back().y) < kMinSegment_m)
      continue;
    out.push_back(p);
  }
  return out;
}

// The part of `line` between arc lengths s0 and s1 [m] (cum[i] = arc length at point i).
std::vector<Point2> sub_line(const std::vector<Point2>& line, const std::vector<double>& cum,
                             double s0, double s1) {
  auto at = [&](double s) {
    auto it = std::upper_bound(cum.begin(), cum.end(), s);
    std::size_t i = it == cum.begin() ? 0 : static_cast<std::size_t>(it - cum.begin()) - 1;
    i = std::min(i, line.size() - 2);
    const double len = cum[i + 1] - cum[i];
    const double t = len > 0 ? std::clamp((s - cum[i]) / len, 0.0, 1.0) : 0.0;
    return Point2{line[i].x + t * (line[i + 1].x - line[i].x),
                  line[i].y + t * (line[i + 1].y - line[i].y)};
  };
  std::vector<Point2> out{at(s0)};
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (cum[i] > s0 && cum[i] < s1) out.push_back(line[i]);
  }
  out.push_back(at(s1));
  return out;
}

Rgb scaled(const Rgb& c, double f) {
  return {static_cast<float>(std::clamp(c[0] * f, 0.0, 1.0)),
          static_cast<float>(std::clamp(c[1] * f, 0.0, 1.0)),
          static_cast<float>(std::clamp(c[2] * f, 0.0, 1.0))};
}

}  // namespace

namespace {

// Unit mitre normals (scaled by the mitre length, clamped) of a deduplicated polyline.
std::vector<Point2> mitre_normals(const std::vector<Point2>& line) {
  const std::size_t n = line.size();
  std::vector<Point2> seg(n - 1), out(n);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double dx = line[i + 1].x - line[i].x, dy = line[i + 1].y - line[i].y;
    const double len = std::hypot(dx, dy);
    seg[i] = {-dy / len, dx / len};
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0) {
      out[i] = seg[0];
    } else if (i == n - 1) {
      out[i] = seg[n - 2];
    } else {
      Point2 m{seg[i - 1].x + seg[i].x, seg[i - 1].y + seg[i].y};
      const double len = std::hypot(m.x, m.y);
      if (len < 1e-9) {
        out[i] = seg[i];
        continue;
      }
      m = {m.x / len, m.y / len};
      const double cos_half = m.x * seg[i].x + m.y * seg[i].y;
      const double scale = std::min(1.0 / std::max(cos_half, 1e-9), kMaxMiter);
      out[i] = {m.x * scale, m.y * scale};
    }
  }
  return out;
}

}  // namespace

std::vector<Point2> offset_line(const std::vector<Point2>& raw, double left_m) {
  const std::vector<Point2> line = dedup(raw);
  if (line.size() < 2) return {};
  const std::vector<Point2> m = mitre_normals(line);
  std::vector<Point2> out(line.size());
  for (std::size_t i = 0; i < line.size(); ++i) {
    out[i] = {line[i].x + left_m * m[i].x, line[i].y + left_m * m[i].y};
  }
  return out;
}

void append_strip(const std::vector<Point2>& raw, double half_width_m, const Rgb& c,
                  std::vector<GroundVertex>& out) {
  const std::vector<Point2> line = dedup(raw);
  const std::size_t n = line.size();
  if (n < 2) return;
  const std::vector<Point2> m = mitre_normals(line);
  auto v = [&](std::size_t i, double side) {
    out.push_back({static_cast<float>(line[i].x + side * half_width_m * m[i].x),
                   static_cast<float>(line[i].y + side * half_width_m * m[i].y), c[0], c[1], c[2]});
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    v(i, -1), v(i + 1, -1), v(i + 1, +1);
    v(i, -1), v(i + 1, +1), v(i, +1);
  }
}

std::vector<std::vector<Point2>> marking_pieces(const Marking& marking, double wear,
                                                std::uint64_t rng_seed) {
  std::vector<std::vector<Point2>> out;
  const std::vector<Point2> line = dedup(marking.line);
  if (line.size() < 2) return out;
  std::vector<double> cum(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) {
    cum[i] = cum[i - 1] + std::hypot(line[i].x - line[i - 1].x, line[i].y - line[i - 1].y);
  }
  const double total = cum.back();

  std::vector<std::pair<double, double>> spans;
  if (marking.kind == MarkingKind::kDashed && marking.dash_m > 0 && marking.gap_m > 0) {
    const double period = marking.dash_m + marking.gap_m;
    for (double s = 0; s < total; s += period)
      spans.emplace_back(s, std::min(total, s + marking.dash_m));
  } else {
    spans.emplace_back(0.0, total);
  }
  SplitMix64 rng(rng_seed);
  for (const auto& [s0, s1] : spans) {
    if (wear <= 0) {
      out.push_back(sub_line(line, cum, s0, s1));
      continue;
    }
    const int chunks = std::max(1, static_cast<int>(std::ceil((s1 - s0) / kWearChunk_m)));
    const double step = (s1 - s0) / chunks;
    for (int k = 0; k < chunks; ++k) {
      if (rng.uniform() < wear) continue;
      out.push_back(sub_line(line, cum, s0 + k * step, s0 + (k + 1) * step));
    }
  }
  return out;
}

GroundGeometry tessellate(const Scene& scene, const Appearance& a, double tile_m) {
  GroundGeometry g;
  const double sun_z = std::sin(a.light_elevation_rad);
  const double horizontal = std::cos(a.light_elevation_rad);
  g.light_dir = {static_cast<float>(horizontal * std::cos(a.light_azimuth_rad)),
                 static_cast<float>(horizontal * std::sin(a.light_azimuth_rad)),
                 static_cast<float>(sun_z)};
  g.ambient = static_cast<float>(0.45 * a.light_intensity);
  g.diffuse = static_cast<float>(0.55 * a.light_intensity);
  // Flat ground facing up receives ambient + diffuse * cos(angle to the sun).
  const double ground_light = g.ambient + g.diffuse * std::max(0.0, sun_z);
  const Palette& p = scene.palette;
  g.grass = scaled(p.grass, ground_light * a.grass_tone);
  g.sky = scaled(p.sky, 0.6 + 0.4 * a.light_intensity);
  const Rgb road = scaled(p.road, ground_light * a.road_tone);
  const Rgb junction = scaled(p.junction, ground_light * a.road_tone);
  const Rgb paint = scaled(p.marking, ground_light * a.marking_brightness);
  const Rgb centre_paint = scaled(p.centre_marking, ground_light * a.marking_brightness);
  g.grass_min = {scene.min.x - scene.grass_margin_m, scene.min.y - scene.grass_margin_m};
  g.grass_max = {scene.max.x + scene.grass_margin_m, scene.max.y + scene.grass_margin_m};

  std::array<std::vector<GroundVertex>, kLayerCount> all;
  for (const auto& j : scene.junctions) {
    for (const auto& t : triangulate(j.outline)) {
      for (int k : t) {
        const Point2& q = j.outline[k];
        all[kJunctionLayer].push_back({static_cast<float>(q.x), static_cast<float>(q.y),
                                       junction[0], junction[1], junction[2]});
      }
    }
  }
  for (const auto& r : scene.roads) append_strip(r.centre, 0.5 * r.width_m, road, all[kRoadLayer]);
  for (std::size_t m = 0; m < scene.markings.size(); ++m) {
    const Marking& mk = scene.markings[m];
    const Rgb& c = mk.kind == MarkingKind::kCentre ? centre_paint : paint;
    for (const auto& piece : marking_pieces(mk, a.marking_wear, a.wear_seed + 7919 * m)) {
      append_strip(piece, 0.5 * mk.width_m, c, all[kMarkingLayer]);
    }
  }

  // Bucket triangles by centroid; std::map keeps the tile order deterministic.
  std::map<std::pair<long, long>, std::size_t> tile_of;
  for (int layer = 0; layer < kLayerCount; ++layer) {
    const auto& tris = all[layer];
    for (std::size_t t = 0; t + 2 < tris.size(); t += 3) {
      const double cx = (tris[t].x + tris[t + 1].x + tris[t + 2].x) / 3.0;
      const double cy = (tris[t].y + tris[t + 1].y + tris[t + 2].y) / 3.0;
      const std::pair<long, long> key{static_cast<long>(std::floor(cx / tile_m)),
                                      static_cast<long>(std::floor(cy / tile_m))};
      auto [it, inserted] = tile_of.try_emplace(key, g.tiles.size());
      if (inserted) {
        GroundTile tile;
        tile.min = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
        tile.max = {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
        g.tiles.push_back(std::move(tile));
      }
      GroundTile& tile = g.tiles[it->second];
      for (int k = 0; k < 3; ++k) {
        const GroundVertex& v = tris[t + k];
        tile.layers[layer].push_back(v);
        tile.min = {std::min(tile.min.x, double(v.x)), std::min(tile.min.y, double(v.y))};
        tile.max = {std::max(tile.max.x, double(v.x)), std::max(tile.max.y, double(v.y))};
      }
    }
  }
  return g;
}

}  // namespace alvinn::render
