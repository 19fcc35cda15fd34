#include "drive/camera/scene_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "render/tessellate.h"

namespace alvinn::drive {

namespace {

std::vector<render::Point2> to_points(const std::vector<Vec2>& shape) {
  std::vector<render::Point2> out;
  out.reserve(shape.size());
  for (const auto& p : shape) out.push_back({p.x, p.y});
  return out;
}

// Distance from p to the polyline `line` [m], and the polyline's unit direction there.
double distance_to(const std::vector<render::Point2>& line, const render::Point2& p,
                   render::Point2& direction) {
  double best = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const double dx = line[i + 1].x - line[i].x, dy = line[i + 1].y - line[i].y;
    const double len2 = dx * dx + dy * dy;
    if (len2 <= 0) continue;
    const double t = std::clamp(((p.x - line[i].x) * dx + (p.y - line[i].y) * dy) / len2, 0.0, 1.0);
    const double d = std::hypot(line[i].x + t * dx - p.x, line[i].y + t * dy - p.y);
    if (d < best) {
      best = d;
      const double len = std::sqrt(len2);
      direction = {dx / len, dy / len};
    }
  }
  return best;
}

// The middle point of a polyline by arc length, and its direction there.
render::Point2 middle(const std::vector<render::Point2>& line, render::Point2& direction) {
  double total = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
    total += std::hypot(line[i + 1].x - line[i].x, line[i + 1].y - line[i].y);
  double s = 0.5 * total;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const double dx = line[i + 1].x - line[i].x, dy = line[i + 1].y - line[i].y;
    const double len = std::hypot(dx, dy);
    if (len > 0 && (s <= len || i + 2 == line.size())) {
      const double t = std::min(s / len, 1.0);
      direction = {dx / len, dy / len};
      return {line[i].x + t * dx, line[i].y + t * dy};
    }
    s -= len;
  }
  direction = {1, 0};
  return line.front();
}

struct EdgeLanes {
  std::vector<const LaneGeometry*> lanes;   // sorted by index, 0 = rightmost
  std::vector<render::Point2> left_border;  // left border of the leftmost lane
};

// A line across the end of `lane`, just short of the junction: solid (a stop line) or
// dashed (give way), between the lane's edge lines.
render::Marking stop_line(const LaneGeometry& lane, bool solid, const SceneOptions& o) {
  const Vec2 a = lane.shape[lane.shape.size() - 2], b = lane.shape.back();
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const double dx = len > 0 ? (b.x - a.x) / len : 1.0, dy = len > 0 ? (b.y - a.y) / len : 0.0;
  const double back = std::min(0.5 * o.stop_line_width_m + 0.1, 0.5 * len);
  const render::Point2 c{b.x - back * dx, b.y - back * dy};
  const double half = 0.5 * lane.width_m - o.edge_inset_m;
  render::Marking m;
  m.line = {{c.x - dy * half, c.y + dx * half}, {c.x + dy * half, c.y - dx * half}};
  m.kind = solid ? render::MarkingKind::kSolid : render::MarkingKind::kDashed;
  m.width_m = o.stop_line_width_m;
  m.dash_m = 0.5;
  m.gap_m = 0.3;
  return m;
}

}  // namespace

render::Rgb decode_rgba(unsigned rgba) {
  return {static_cast<float>(rgba & 0xffu) / 255.0f,
          static_cast<float>((rgba >> 8) & 0xffu) / 255.0f,
          static_cast<float>((rgba >> 16) & 0xffu) / 255.0f};
}

SceneBuilder::SceneBuilder(const SceneOptions& options) : options_(options) {
  meshes_.push_back(render::builtin_car_mesh());
  // Sorted so mesh indices do not depend on hash order.
  std::map<std::string, std::string> sorted(options.type_meshes.begin(), options.type_meshes.end());
  std::map<std::string, int> file_index;
  for (const auto& [type, file] : sorted) {
    auto it = file_index.find(file);
    if (it == file_index.end()) {
      meshes_.push_back(render::load_mesh(file, options.meshes_y_up
                                                    ? render::MeshAxes::kZForwardYUp
                                                    : render::MeshAxes::kXForwardZUp));
      it = file_index.emplace(file, static_cast<int>(meshes_.size()) - 1).first;
    }
    type_to_mesh_[type] = it->second;
  }
}

render::Scene SceneBuilder::build_static(const RoadNetwork& network) const {
  render::Scene scene;
  scene.meshes = meshes_;
  scene.min = {network.min.x, network.min.y};
  scene.max = {network.max.x, network.max.y};

  for (const auto& j : network.junctions) {
    if (j.shape.size() >= 3) scene.junctions.push_back({to_points(j.shape)});
  }
  std::map<std::string, EdgeLanes> edges;  // ordered: deterministic marking order
  for (const auto& lane : network.lanes) {
    if (lane.shape.size() < 2) continue;
    scene.roads.push_back({to_points(lane.shape), lane.width_m});
    if (!lane.internal) edges[lane.edge_id].lanes.push_back(&lane);
  }

  const double mw = options_.marking_width_m;
  for (auto& [id, e] : edges) {
    std::sort(e.lanes.begin(), e.lanes.end(),
              [](const LaneGeometry* a, const LaneGeometry* b) { return a->index < b->index; });
    const LaneGeometry& top = *e.lanes.back();
    e.left_border = render::offset_line(to_points(top.shape), 0.5 * top.width_m);
  }

  // Two-way roads: an edge whose leftmost border runs back along another edge's leftmost
  // border (SUMO puts opposite directions side by side) gets one centre line, not two
  // edge lines. The pair is painted once, by the edge with the smaller id.
  std::map<std::string, std::string> opposite;
  for (const auto& [id, e] : edges) {
    if (e.left_border.size() < 2) continue;
    render::Point2 dir_e;
    const render::Point2 mid = middle(e.left_border, dir_e);
    for (const auto& [other_id, o] : edges) {
      if (other_id == id || o.left_border.size() < 2) continue;
      render::Point2 dir_o;
      if (distance_to(o.left_border, mid, dir_o) < 0.5 &&
          dir_e.x * dir_o.x + dir_e.y * dir_o.y < -0.7) {
        opposite[id] = other_id;
        break;
      }
    }
  }

  for (const auto& [id, e] : edges) {
    const LaneGeometry& right = *e.lanes.front();
    const LaneGeometry& top = *e.lanes.back();
    scene.markings.push_back({render::offset_line(to_points(right.shape),
                                                  -(0.5 * right.width_m - options_.edge_inset_m)),
                              render::MarkingKind::kSolid, mw});
    for (std::size_t i = 0; i + 1 < e.lanes.size(); ++i) {
      const LaneGeometry& l = *e.lanes[i];
      scene.markings.push_back({render::offset_line(to_points(l.shape), 0.5 * l.width_m),
                                render::MarkingKind::kDashed, mw, options_.dash_m, options_.gap_m});
    }
    auto opp = opposite.find(id);
    if (opp == opposite.end()) {
      scene.markings.push_back(
          {render::offset_line(to_points(top.shape), 0.5 * top.width_m - options_.edge_inset_m),
           render::MarkingKind::kSolid, mw});
    } else if (id < opp->second) {
      scene.markings.push_back({e.left_border, render::MarkingKind::kCentre, mw});
    }
  }
  // Stop lines where a lane ends at a traffic light, give-way lines (dashed) where it must
  // yield; U-turn links do not count (SUMO makes them minor even on a plain road).
  for (const auto& lane : network.lanes) {
    if (lane.internal || lane.shape.size() < 2) continue;
    bool stop = false, give_way = false;
    for (const LaneLink& k : lane.links) {
      if (k.turnaround) continue;
      stop = stop || k.signalled;
      give_way = give_way || k.yields;
    }
    if (!stop && !give_way) continue;
    scene.markings.push_back(stop_line(lane, stop, options_));
  }
  scene.markings.erase(std::remove_if(scene.markings.begin(), scene.markings.end(),
                                      [](const render::Marking& m) { return m.line.size() < 2; }),
                       scene.markings.end());
  return scene;
}

void SceneBuilder::vehicles(const std::vector<VehicleState>& traffic,
                            std::vector<render::VehicleInstance>& out) const {
  out.resize(traffic.size());
  for (std::size_t i = 0; i < traffic.size(); ++i) {
    const VehicleState& v = traffic[i];
    render::VehicleInstance& r = out[i];
    const auto it = type_to_mesh_.find(v.type);
    r.mesh = it == type_to_mesh_.end() ? 0 : it->second;
    r.x = v.x;
    r.y = v.y;
    r.heading_rad = v.heading_rad;
    r.length_m = v.length_m;
    r.width_m = v.width_m;
    r.height_m = v.height_m;
    r.colour = decode_rgba(v.rgba);
  }
}

}  // namespace alvinn::drive
