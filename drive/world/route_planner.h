#pragma once
// Routes on the road network read back from SUMO: the edge graph, the ego's route (given,
// looped, or picked automatically), its centre-line Path, and random routes for traffic.

#include <cstdint>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "drive/world/path.h"
#include "drive/world/world_types.h"

namespace alvinn::drive {

// The edge-level graph of a RoadNetwork (junction-internal lanes skipped). Holds pointers
// into the network, which must outlive it.
class RoadGraph {
 public:
  explicit RoadGraph(const RoadNetwork& net);

  bool has_edge(const std::string& edge) const { return edges_.count(edge) > 0; }
  // Lanes of an edge by index (0 = rightmost); empty for an unknown edge.
  const std::vector<const LaneGeometry*>& lanes(const std::string& edge) const;
  double length_m(const std::string& edge) const;
  // Edges reachable from the end of `edge` (by any lane), without or with U-turns.
  std::vector<std::string> successors(const std::string& edge, bool allow_turnaround) const;
  // True if some lane of `from` links to some lane of `to`.
  bool connected(const std::string& from, const std::string& to) const;
  // All non-internal edge ids in a fixed (sorted) order.
  const std::vector<std::string>& edge_ids() const { return ids_; }

 private:
  struct Edge {
    std::vector<const LaneGeometry*> lanes;
  };
  std::unordered_map<std::string, Edge> edges_;
  std::unordered_map<std::string, const LaneGeometry*> lane_by_id_;
  std::vector<std::string> ids_;
};

// Checks the route (every edge exists, consecutive edges are connected, looping closes) and
// returns its problems as text (empty = fine).
std::vector<std::string> check_route(const RoadGraph& g, const std::vector<std::string>& route,
                                     bool loop);

// Repeats a looped route until it is at least `min_length_m` long (returns it unchanged when
// not looped).
std::vector<std::string> repeat_route(const RoadGraph& g, const std::vector<std::string>& route,
                                      bool loop, double min_length_m);

// "Keep driving" from `start`: follows the straightest successor, preferring edges not yet
// used, until `min_length_m` or a dead end. Deterministic.
std::vector<std::string> drive_on_from(const RoadGraph& g, const std::string& start,
                                       double min_length_m);

// A long drivable route on any network: drive_on_from() from the longest edges, keeping the
// longest result (up to `min_length_m`). Empty when the network has no edges.
std::vector<std::string> auto_route(const RoadGraph& g, double min_length_m);

// A random route for traffic from `start` (random successors, U-turns only at dead ends),
// up to `max_length_m` or `max_edges`.
std::vector<std::string> random_route(const RoadGraph& g, const std::string& start,
                                      std::mt19937_64& rng, double max_length_m, int max_edges);

// The centre line of `route` on lane `lane` (clamped per edge; switched where that lane has
// no connection to the next edge), lane shapes joined end to end.
Path route_path(const RoadGraph& g, const std::vector<std::string>& route, int lane);

}  // namespace alvinn::drive
