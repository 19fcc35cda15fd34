#pragma once
// What a road network holds, counted from the geometry World reads back: for `alvinn net`,
// which prints it after an import, and for tests. Pure data, no SUMO.

#include <string>
#include <vector>

#include "drive/world/world_types.h"

namespace alvinn::drive {

// Lanes open to one SUMO vehicle class.
struct ClassLanes {
  std::string vclass;  // "passenger", "bus", ...
  int lanes = 0;
  double km = 0;  // [km] of those lanes
};

// The counts of one network (junction-internal lanes and junctions left out).
struct NetworkSummary {
  int edges = 0;
  int lanes = 0;
  double road_km = 0;  // [km] of edges (each edge once, whatever its lanes)
  double lane_km = 0;  // [km] of lanes
  int junctions = 0;
  int traffic_lights = 0;
  int lanes_open_to_all = 0;         // lanes without a class restriction
  std::vector<ClassLanes> by_class;  // every class some restricted lane names, by name
};

// Counts `net`. A class's lanes include those open to all.
NetworkSummary summarize_network(const RoadNetwork& net);

// The summary as a few lines of text (km to 0.01), each ending in a newline.
std::string describe_network(const NetworkSummary& s);

}  // namespace alvinn::drive
