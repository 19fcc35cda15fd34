#pragma once
// What the ego must obey at its next junction, read from SUMO for the current step: the
// state of its link (traffic light colour, or major/minor road at an unsignalled junction)
// and the vehicles that have priority over that link. Only this file and world.cpp use
// libsumo; a World must be running.

#include <limits>
#include <string>

namespace alvinn::drive {

class World;

inline constexpr double kFoeAccelMps2 = 2.6;      // [m/s^2] SUMO's default acceleration
inline constexpr double kWaitingFoeRangeM = 30.0;  // [m] waiting foes farther away stay put
inline constexpr double kSideTurnRad = 0.5;        // [rad] a smaller heading change is no turn

// One link's state at this step, as SUMO's link state letters have it.
struct LinkStatus {
  // 'G' green (priority), 'g' green but yield (permissive turn), 'y' amber, 'r' red, 'u' red
  // and amber (about to turn green), 'o' signal off (yield), 'O' signal off (priority),
  // 'M' major road, 'm' minor road (yield), '=' equal rank (right before left), 's' stop
  // sign (a priority_stop junction's minor road), 'w' all-way stop, 'Z' zipper;
  // '?' when SUMO has no link between the two lanes.
  char state = '?';
  // [s] while the link's light is amber ('y'): the time until it changes (to red), from
  // SUMO's signal programme (+inf otherwise, or when not known).
  double switch_in_s = std::numeric_limits<double>::infinity();
  // [s] earliest time a vehicle with priority over this link reaches the junction at its
  // current speed (+inf when none is approaching within the range asked for).
  double foe_arrival_s = std::numeric_limits<double>::infinity();
  // [s] the same if each foe sped up at once (kFoeAccelMps2 up to its lane's speed limit):
  // a foe creeping or waiting just before the junction may be there sooner than its speed
  // says. Waiting foes count only within kWaitingFoeRangeM of the junction and not at an
  // all-way stop ('w'), a zipper ('Z') or right before left ('='), where waiting foes may
  // be waiting for the ego in turn.
  double foe_arrival_accel_s = std::numeric_limits<double>::infinity();
  // [m] distance of that vehicle to the junction (+inf when none).
  double foe_distance_m = std::numeric_limits<double>::infinity();
  // [s] earliest time a vehicle on another lane of the ego's edge, on the inside of its turn
  // (the lanes to the right of a right turn, to the left of a left one), reaches the junction
  // at its current speed: the ego's turn sweeps across those lanes' paths, and without
  // internal lanes SUMO's cars take the junction at full speed (+inf when none, or no turn).
  double side_arrival_s = std::numeric_limits<double>::infinity();
  std::string side_id;  // that vehicle ("" when none)
  bool foe_in_junction = false;  // a vehicle is on a lane inside the junction that crosses ours
  // The vehicle of the two above (the one inside the junction first), "" when none.
  std::string foe_id;
};

// True for a red or amber light ('r', 'u', 'y').
bool is_stop_signal(char state);
// True for a stop sign: a full stop at the line first, then give way ('s' and 'w').
bool is_stop_sign(char state);
// True for a light that forbids entering: red or red-amber ('r', 'u'); amber does not.
bool is_red(char state);
// True for links that must give way to foes ('m', 'g', 'o', '=', 's', 'w', 'Z').
bool must_yield(char state);

// The link from the end of lane `from_lane` to lane `to_lane` now. With `with_foes`, also the
// vehicles with priority over it (SUMO's foe lanes of the link, up to `range_m` before the
// junction; the ego never counts) and those inside the junction on lanes that cross it.
// Throws alvinn::Error naming the world's network if SUMO fails.
// With `turn_rad` (the heading change across the junction, + = left; beyond kSideTurnRad a
// turn) also side_arrival_s.
LinkStatus link_status(const World& world, const std::string& from_lane,
                       const std::string& to_lane, bool with_foes, double range_m,
                       double turn_rad = 0);

}  // namespace alvinn::drive
