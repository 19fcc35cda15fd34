#pragma once
// Routes on the road network read back from SUMO: the edge graph (only the lanes open to the
// ego's vehicle class), the ego's route (given, looped, between two edges, or planned: long,
// turning both ways at junctions, never into a dead end), the lanes it drives on each edge
// (changing lanes before a junction, as a driver does, to reach a lane that leads on), its
// centre-line Path with those lane changes and the junction crossings in it, and random
// routes for traffic.

#include <cstdint>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "drive/world/path.h"
#include "drive/world/world_types.h"

namespace alvinn::drive {

struct Scenario;

// The SUMO vehicle class the ego is unless told otherwise.
inline constexpr const char* kDefaultVehicleClass = "passenger";

// True if `lane` allows SUMO vehicle class `vclass` (a lane with no allowed list allows all).
bool lane_allows(const LaneGeometry& lane, const std::string& vclass);

// The edge-level graph of a RoadNetwork for one vehicle class: junction-internal lanes and
// lanes closed to the class are left out (an edge with no lane open to it does not exist
// here). Holds pointers into the network, which must outlive it.
class RoadGraph {
 public:
  explicit RoadGraph(const RoadNetwork& net,
                     const std::string& vehicle_class = kDefaultVehicleClass);

  const std::string& vehicle_class() const { return vclass_; }
  bool has_edge(const std::string& edge) const { return edges_.count(edge) > 0; }
  // Lanes of an edge open to the class, rightmost first (lane->index is SUMO's index); empty
  // for an unknown edge.
  const std::vector<const LaneGeometry*>& lanes(const std::string& edge) const;
  // A lane of the graph by SUMO id, or nullptr.
  const LaneGeometry* lane(const std::string& lane_id) const;
  double length_m(const std::string& edge) const;
  // Edges reachable from the end of `edge` (by any lane), without or with U-turns.
  std::vector<std::string> successors(const std::string& edge, bool allow_turnaround) const;
  // True if some lane of `from` links to some lane of `to`.
  bool connected(const std::string& from, const std::string& to) const;
  // The lanes of `from` that link to some lane of `to`, rightmost first.
  std::vector<const LaneGeometry*> lanes_to(const std::string& from, const std::string& to) const;
  // All edge ids in a fixed (sorted) order.
  const std::vector<std::string>& edge_ids() const { return ids_; }
  // For an edge of the network whose lanes are all closed to the class: the classes they
  // allow ("bus, taxi"); "" otherwise.
  std::string classes_of_closed_edge(const std::string& edge) const;

 private:
  struct Edge {
    std::vector<const LaneGeometry*> lanes;
  };
  std::string vclass_;
  std::unordered_map<std::string, Edge> edges_;
  std::unordered_map<std::string, const LaneGeometry*> lane_by_id_;
  std::vector<std::string> ids_;
  std::unordered_map<std::string, std::vector<std::string>> closed_;  // edge -> its classes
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

// The edges of the largest strongly connected part of the graph (U-turns left out, by total
// length), sorted: from each of them a vehicle can drive on for ever without a U-turn. Empty
// when no edge lies on a cycle.
std::vector<std::string> endless_core(const RoadGraph& g);

// The shortest route (by length, no U-turns) from edge `from` to edge `to`, both included;
// empty when there is none. [from] when from == to.
std::vector<std::string> shortest_route(const RoadGraph& g, const std::string& from,
                                        const std::string& to);

// A long route from `start` that turns left, right or goes straight at junctions (a seeded
// random pick, edges not yet driven first, turns the lanes leave no room for avoided) and
// never enters a dead end: it reaches endless_core() by the shortest way and stays in it,
// until `min_length_m`. Where the network has no such core it falls back to drive_on_from().
// `lane` is the lane the ego starts on. Same inputs, same route.
std::vector<std::string> turning_route(const RoadGraph& g, const std::string& start,
                                       double min_length_m, std::uint64_t seed, int lane);

// turning_route() from a start edge picked with `seed` among the core's longer edges; empty
// when the network has no edges.
std::vector<std::string> auto_turning_route(const RoadGraph& g, double min_length_m,
                                            std::uint64_t seed, int lane);

// The ego's route for `s`: its edge list (checked, looped if asked), the shortest route from
// ego.start_edge to ego.destination, a turning_route() from ego.start_edge, or an
// auto_turning_route(); at least `min_length_m` long unless the route given ends sooner.
// Throws alvinn::Error naming the scenario's file (its network for --net) for an edge that
// does not exist or is closed to the ego's class, a broken route, or no route between the
// two edges.
std::vector<std::string> plan_ego_route(const RoadGraph& g, const Scenario& s, double min_length_m,
                                        std::uint64_t seed);

// How a car that left its route (a missed turn) gets back on course: the route replan_route()
// made and what it leads to.
struct Replan {
  std::vector<std::string> route;  // from the edge the car is on; empty when it is no edge of g
  // kDestination: the shortest way to the old route's last edge; kRejoin: the destination is
  // out of reach, so the shortest way back onto a later edge of the old route, then the old
  // route on from there; kDriveOn: neither is reachable (drive_on_from()).
  enum class Kind { kDestination, kRejoin, kDriveOn } kind = Kind::kDriveOn;
};

// Re-plans for a car on edge `from` that is not on `route` (it missed a turn): what a teacher
// in the passenger seat would say, "then we go this way" (Replan says which way). `passed` is
// the index in `route` of the last route edge the car drove (only later edges count for a
// rejoin). At least `min_length_m` long where drive_on_from() is the answer. Deterministic.
Replan replan_route(const RoadGraph& g, const std::vector<std::string>& route, std::size_t passed,
                    const std::string& from, double min_length_m);

// The lane of `net` (junction-internal lanes too) that a car at `p` heading `heading_rad` is
// driving on: the nearest lane centre line within its half width plus `margin_m` whose
// direction there is within 60° of the heading; nullptr when there is none (off the road).
const LaneGeometry* lane_at(const RoadNetwork& net, Vec2 p, double heading_rad,
                            double margin_m = 0.5);

// The first lane of an edge of the graph that `lane` is or leads to: `lane` itself for a
// normal lane; for a junction-internal lane the lane its links reach (through up to 4
// internal lanes of `net`); nullptr when that edge is not in the graph (closed to its class).
const LaneGeometry* lane_ahead(const RoadGraph& g, const RoadNetwork& net,
                               const LaneGeometry& lane);

// A random route for traffic from `start` (random successors, U-turns only at dead ends),
// up to `max_length_m` or `max_edges`.
std::vector<std::string> random_route(const RoadGraph& g, const std::string& start,
                                      std::mt19937_64& rng, double max_length_m, int max_edges);

// One edge of a route as the ego drives it, with where it lies on the route's Path.
struct RouteLeg {
  std::string edge;
  const LaneGeometry* entry_lane = nullptr;  // the lane the ego is on where the edge begins
  const LaneGeometry* exit_lane = nullptr;   // the lane it leaves by (links to the next edge)
  double s_begin_m = 0;                      // [m] arc length on the Path where the edge begins
  double s_end_m = 0;          // [m] where it ends (the stop line of the junction ahead)
  double change_begin_m = -1;  // [m] lane change from entry to exit lane between these two
  double change_end_m = -1;    //     (both -1 when the edge is driven on one lane)
  double turn_rad = 0;         // [rad] heading change into the next edge, + = left (0 last)
};

// A route's centre line and its legs.
struct RoutePath {
  Path path;
  std::vector<RouteLeg> legs;
};

// How far ahead of a junction a lane change is finished, and how long it takes.
struct LaneChangeOptions {
  double length_m = 40;      // [m] length of a change by one lane (about 3 s at 13 m/s)
  double min_length_m = 12;  // [m] shortest change the path will make on a short edge
  double end_before_m = 15;  // [m] finished this far before the end of the edge
};

// The lanes the ego drives on each edge of `route` (first edge entered on lane `lane`,
// clamped): on each edge it leaves by the lane that leads to the next edge nearest to
// `lane` (keep to the driver's lane where the road allows), entering the next edge on the
// lane that link reaches. Needs a route whose consecutive edges are connected.
std::vector<RouteLeg> plan_lanes(const RoadGraph& g, const std::vector<std::string>& route,
                                 int lane);

// The centre line of `route` driven as plan_lanes() says: each edge's lane shape, blended
// smoothly from the entry to the exit lane where they differ (a lane change finished
// `end_before_m` before the junction), and the junction crossed on a curve tangent to both
// lanes (lanes that already meet end to end are joined as they are).
RoutePath route_path_with_lanes(const RoadGraph& g, const std::vector<std::string>& route, int lane,
                                const LaneChangeOptions& options = {});

// route_path_with_lanes(...).path.
Path route_path(const RoadGraph& g, const std::vector<std::string>& route, int lane);

}  // namespace alvinn::drive
