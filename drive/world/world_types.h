#pragma once
// Plain data that drive::World hands out: road geometry read back from SUMO and the
// traffic state of one step. No libsumo types leak out of World; everything here is SI
// (metres, seconds, radians) in SUMO's metric x/y frame, heading counter-clockwise from +x.

#include <string>
#include <vector>

namespace alvinn::drive {

struct Vec2 {
  double x = 0;  // [m]
  double y = 0;  // [m]
};

// A connection from the end of one lane to the start of another, as SUMO reports it.
struct LaneLink {
  std::string lane_id;      // the approached lane
  bool turnaround = false;  // a U-turn onto the opposite direction (SUMO direction "t")
  // Controlled by a traffic light (SUMO link state G/g/y/r/u/o at the start), or one that
  // must yield or stop (s, w, m, =): the lane ends at a stop line (or a give-way line).
  bool signalled = false;
  bool yields = false;
};

// One lane as SUMO describes it (junction-internal lanes included, flagged).
struct LaneGeometry {
  std::string id;                 // SUMO lane id, e.g. "e1_0"
  std::string edge_id;            // SUMO edge id ("" never; internal edges start with ':')
  int index = 0;                  // 0 = rightmost lane of the edge
  std::vector<Vec2> shape;        // centre line, in driving direction [m]
  double width_m = 3.2;           // [m]
  double speed_limit_mps = 13.9;  // [m/s]
  bool internal = false;          // junction-internal lane
  double length_m = 0;            // [m] along the centre line
  std::vector<LaneLink> links;    // where a vehicle can go from the end of this lane
  // SUMO vehicle classes allowed on this lane (empty = all).
  std::vector<std::string> allowed;
};

// A junction's outline polygon (may be empty for dead ends).
struct JunctionGeometry {
  std::string id;
  std::vector<Vec2> shape;  // [m]
};

// The static road network of a scenario.
struct RoadNetwork {
  std::vector<LaneGeometry> lanes;
  std::vector<JunctionGeometry> junctions;
  Vec2 min, max;  // bounding box of all shapes [m]
  // Signal programs (SUMO traffic-light ids).
  int traffic_lights = 0;
};

// Another road user at one instant. The pose is the vehicle's geometric centre (World
// converts from SUMO's front-bumper reference), heading counter-clockwise from +x.
struct VehicleState {
  std::string id;
  std::string type;                                    // SUMO vehicle type id
  double x = 0, y = 0;                                 // centre [m]
  double heading_rad = 0;                              // [rad]
  double speed_mps = 0;                                // [m/s]
  double length_m = 5, width_m = 1.8, height_m = 1.5;  // [m]
  unsigned rgba = 0xff808080u;                         // colour SUMO assigns, 0xAABBGGRR
};

// The ego car's pose, centre of the rear axle as in the kinematic bicycle model.
struct EgoPose {
  double x = 0, y = 0;     // rear-axle centre [m]
  double heading_rad = 0;  // [rad], counter-clockwise from +x
  double speed_mps = 0;    // [m/s]
};

}  // namespace alvinn::drive
