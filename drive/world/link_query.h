#pragma once
// What the junction in front of the ego says about one connection (lane to next lane) at
// this instant: SUMO's link state (traffic light colour or right-of-way class) and, when the
// connection must yield, the first priority vehicle approaching a foe lane. The episode's
// infraction checks ask this when the ego's front crosses a stop line. Behind drive::World
// (implemented in world.cpp, the one libsumo user); valid while the World lives.

#include <string>

namespace alvinn::drive {

class World;

// The state of one connection as SUMO reports it.
struct LinkStatus {
  bool found = false;  // the connection exists (from_lane links to to_lane)
  // SUMO's link state letter: 'G'/'g' green (major/minor), 'y' amber, 'r' red, 'u' red-amber,
  // 'o'/'O' signal off, 'M' major (priority road), 'm' minor (yield), '=' all-way stop,
  // 's' stop sign, 'w' zipper, '-' dead end; '?' when not found.
  char state = '?';
  bool red = false;          // 'r' or 'u': the light forbids entering
  bool must_yield = false;   // 'g', 'm', '=', 's', 'w': foes with priority go first
  bool signalled = false;    // the connection is controlled by a traffic light
  std::string foe_id;        // must_yield: a priority vehicle approaching a foe lane, or ""
  double foe_eta_s = 0;      // [s] its time to reach the junction (0 = already on it)
};

// The connection from lane `from_lane` to lane `to_lane` (a lane of the next edge) now.
// A foe counts when it is on a junction-internal lane that crosses this connection, or on an
// incoming foe lane with priority and would reach the junction within `yield_horizon_s` [s]
// at its current speed. Throws alvinn::Error naming the scenario's file if SUMO fails.
LinkStatus query_link(const World& world, const std::string& from_lane, const std::string& to_lane,
                      double yield_horizon_s);

}  // namespace alvinn::drive
