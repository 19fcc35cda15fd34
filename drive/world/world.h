#pragma once
// drive::World: one SUMO simulation in this process (libsumo), the only code that touches
// libsumo. It reads the road network back once at start, keeps the traffic state of each
// step (ego excluded) and lets the ego be placed by pose (moveToXY, keepRoute 2) so that the
// traffic sees it and reacts. SI units only leave this class. For diagnostics, the
// environment variable ALVINN_SUMO_FCD=FILE has SUMO write its trace of every vehicle
// (--fcd-output: lane, position, speed each step) to FILE.

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "drive/world/scenario.h"
#include "drive/world/world_types.h"

namespace alvinn::drive {

class RoadGraph;

// Settings that are not part of the scenario file.
struct WorldOptions {
  std::uint64_t seed = 1;           // SUMO's --seed and the traffic route generator
  double ego_length_m = 4.5;        // [m] the ego's box as SUMO sees it
  double ego_width_m = 1.8;         // [m]
  double ego_front_offset_m = 3.6;  // [m] rear axle to front bumper (SUMO's reference point)
  // Choose the ego's vehicle class (scenario's ego.vclass, or automatic) and keep graph() to
  // the lanes open to it, refusing a network without one; false: graph() has every lane
  // and no class is chosen (a network's summary, which drives nothing).
  bool for_ego = true;
  // [s] A traffic vehicle (never the ego) that has stood still this long at the head of its
  // queue (no vehicle within 15 m ahead of it), not before a red or amber light and not
  // keeping a stop of its route is
  // removed from the network, and a new one added in its place when set_traffic() keeps a
  // count: SUMO's own deadlock breaker (its --time-to-teleport, 300 s, which also checks
  // only a lane's first vehicle) with a shorter patience, well below the ego's stuck limit
  // (60 s), and for traffic only (SUMO's would teleport the ego too). 0 turns it off.
  double traffic_patience_s = 40.0;
};

// One running SUMO simulation. Only one may exist per process (libsumo is global state) and
// all calls must come from one thread; the destructor closes SUMO. Constructing a second one
// while one exists fails an ALVINN_CHECK. Every libsumo exception is translated here into
// alvinn::Error naming the scenario's file (SUMO's own aborts cannot be caught: see workers).
class World {
 public:
  // Starts SUMO on the scenario's built network (convert_network() first) or .sumocfg,
  // reads the road network back and chooses the ego's vehicle class (see ego_vclass()).
  // Throws alvinn::Error naming the file if SUMO refuses it, or if no lane is open to the
  // ego's class (the message lists the classes its lanes do allow).
  World(const Scenario& scenario, const WorldOptions& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Lanes (internal ones included), widths, links and junction shapes, read once at start.
  const RoadNetwork& road_network() const { return network_; }
  // The edge graph of the lanes of road_network() open to the ego's class (all lanes when
  // !WorldOptions::for_ego): routes and paths use only these.
  const RoadGraph& graph() const { return *graph_; }
  // A link from the end of one lane to the start of another, as road_network() has it.
  struct LinkRef {
    const LaneGeometry* from;
    const LaneGeometry* to;
    const LaneLink* link;
  };
  // The links of road_network() into the lanes of edge `edge_id` (none for an unknown edge),
  // indexed once at start.
  const std::vector<LinkRef>& links_into_edge(const std::string& edge_id) const;
  // The ego's SUMO vehicle class: the scenario's ego.vclass; else "passenger" when some lane
  // allows passenger cars; else the network's only class, pedestrians and bicycles aside
  // (a circuit open to one class). "" when !WorldOptions::for_ego. Traffic has this class.
  const std::string& ego_vclass() const { return ego_vclass_; }

  // Adds the ego vehicle on `route` (edges of graph(), must exist) at lane `lane` (an index
  // into graph().lanes(edge), 0 = the rightmost lane open to the ego); call once before
  // the first step(). Throws alvinn::Error if SUMO rejects the route.
  void add_ego(const std::vector<std::string>& route, int lane);
  // Keeps `count` traffic vehicles on random routes of graph() (re-adding one whenever one
  // arrives), inserted where there is free space. The seed picks each vehicle's start,
  // route, type (a few car and van types of the ego's class) and SUMO's speed factors and
  // positions. Call before the first step().
  void set_traffic(int count);

  // Places the ego (rear-axle pose; converted to SUMO's front bumper and degrees) for the
  // next step, on the lane of its route nearest to it (passed to SUMO as the edge and lane
  // it is on, keepRoute 1): SUMO sees the ego on a real lane, in junctions too, so traffic
  // brakes and yields for it. Throws alvinn::Error naming the scenario's file if SUMO
  // refuses.
  void set_ego(const EgoPose& pose);
  // The lane SUMO has the ego on ("" before it is inserted, or off the network): for tests
  // and diagnostics.
  std::string ego_lane_id() const;
  // Advances SUMO one step and refreshes vehicles(). Throws alvinn::Error naming the
  // scenario's file if SUMO fails.
  void step();
  // [s] SUMO's simulation time.
  double time_s() const { return time_s_; }
  // [s] SUMO's step length.
  double step_s() const { return step_s_; }
  // The traffic of the current step (ego excluded), centre poses in radians.
  const std::vector<VehicleState>& vehicles() const { return vehicles_; }
  // Vehicles whose static data (type, size, colour) is cached: those in the network now,
  // never the ones that left (for tests and diagnostics).
  std::size_t cached_vehicle_count() const;
  // Traffic vehicles removed so far for standing too long (WorldOptions::traffic_patience_s).
  int traffic_removed() const { return traffic_removed_; }
  // The file this world's errors name (the scenario's or the network's).
  const std::string& source_file() const { return source_; }

 private:
  // What does not change during a vehicle's life, read once per vehicle id.
  struct StaticInfo {
    std::string type;
    double length_m, width_m, height_m;
    unsigned rgba;
    double stopped_since_s = -1;  // when it last came to a standstill; -1 while it moves
  };
  void remove_stalled_traffic(const std::vector<std::string>& stalled);
  void read_network();
  void read_vehicles();
  void add_traffic_vehicle();
  void choose_ego_vclass(const std::string& requested);
  void add_traffic_types();

  std::string source_;  // the file named in errors
  WorldOptions options_;
  double step_s_ = 0.1;
  double time_s_ = 0;
  RoadNetwork network_;
  std::unique_ptr<RoadGraph> graph_;
  std::string ego_vclass_;
  std::vector<std::string> ego_route_;
  std::size_t ego_route_index_ = 0;  // the route edge the ego was last placed on
  // The lane of that edge SUMO has the ego on while its front is past that lane's end (in
  // the junction): the lane it left by, not the one whose end is nearest (-1: none yet).
  int ego_held_lane_ = -1;
  std::vector<std::string> traffic_types_;
  std::vector<VehicleState> vehicles_;
  std::vector<std::string> ids_;
  std::unordered_map<std::string, StaticInfo> static_cache_;
  std::unordered_map<std::string, std::vector<LinkRef>> links_into_edge_;
  int traffic_target_ = 0;
  int traffic_removed_ = 0;
  int traffic_counter_ = 0;
  bool has_ego_ = false;
  std::mt19937_64 rng_;
  std::vector<std::string> spawn_edges_;    // traffic starts here
  std::vector<double> spawn_cumulative_m_;  // cumulative lengths for weighted picks
};

}  // namespace alvinn::drive
