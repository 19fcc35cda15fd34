#include "drive/world/network_summary.h"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <map>
#include <unordered_map>

namespace alvinn::drive {

NetworkSummary summarize_network(const RoadNetwork& net) {
  NetworkSummary s;
  std::unordered_map<std::string, double> edge_m;  // longest lane per edge [m]
  std::map<std::string, ClassLanes> classes;
  double open_km = 0;
  for (const LaneGeometry& l : net.lanes) {
    if (l.internal) continue;
    ++s.lanes;
    s.lane_km += l.length_m / 1000.0;
    double& e = edge_m[l.edge_id];
    e = std::max(e, l.length_m);
    if (l.allowed.empty()) {
      ++s.lanes_open_to_all;
      open_km += l.length_m / 1000.0;
    }
    for (const std::string& c : l.allowed) {
      ClassLanes& cl = classes[c];
      cl.vclass = c;
      ++cl.lanes;
      cl.km += l.length_m / 1000.0;
    }
  }
  s.edges = static_cast<int>(edge_m.size());
  for (const auto& [id, m] : edge_m) s.road_km += m / 1000.0;
  for (const JunctionGeometry& j : net.junctions)
    if (j.id.empty() || j.id[0] != ':') ++s.junctions;
  s.traffic_lights = net.traffic_lights;
  // Cars are always reported, even when no lane names them.
  if (s.lanes_open_to_all > 0 || classes.empty()) classes["passenger"].vclass = "passenger";
  for (auto& [name, cl] : classes) {
    cl.lanes += s.lanes_open_to_all;
    cl.km += open_km;
    s.by_class.push_back(cl);
  }
  return s;
}

std::string describe_network(const NetworkSummary& s) {
  char line[256];
  std::string out;
  std::snprintf(line, sizeof line, "road: %.2f km (%d edges; %d lanes, %.2f km of lanes)\n",
                s.road_km, s.edges, s.lanes, s.lane_km);
  out += line;
  std::snprintf(line, sizeof line, "junctions: %d, with traffic lights: %d\n", s.junctions,
                s.traffic_lights);
  out += line;
  std::snprintf(line, sizeof line, "lanes open to every class: %d\n", s.lanes_open_to_all);
  out += line;
  // The common classes, and any other that has lanes where cars have none or fewer (a
  // circuit's "vip", a bus lane's "bus" is among the common ones); the rest is counted.
  static const char* const kCommon[] = {"passenger",  "taxi",    "bus",       "truck",
                                        "motorcycle", "bicycle", "pedestrian"};
  int car_lanes = 0;
  for (const ClassLanes& c : s.by_class)
    if (c.vclass == "passenger") car_lanes = c.lanes;
  out += "lanes by vehicle class:";
  int shown = 0, others = 0;
  for (const ClassLanes& c : s.by_class) {
    const bool common = std::find_if(std::begin(kCommon), std::end(kCommon), [&](const char* k) {
                          return c.vclass == k;
                        }) != std::end(kCommon);
    if (!common && c.lanes <= car_lanes) {
      ++others;
      continue;
    }
    std::snprintf(line, sizeof line, "%s %s %d (%.2f km)", shown++ == 0 ? "" : ",",
                  c.vclass.c_str(), c.lanes, c.km);
    out += line;
  }
  if (shown == 0) out += " none";
  if (others > 0) {
    std::snprintf(line, sizeof line, "; %d other classes as many as cars or fewer", others);
    out += line;
  }
  out += "\n";
  return out;
}

}  // namespace alvinn::drive
