#pragma once
// Route commands (conditional imitation learning, Codevilla et al. 2018): what a navigator
// tells the driver as a junction approaches — follow the lane, turn left, turn right, go
// straight — derived from the ego's planned route. Pure geometry on the network read back
// from SUMO; works on any network (hand-built, generated, OSM).
//
// When: a junction's command holds from kCommandLeadM of arc length before its stop line
// until the path has crossed it (the entry of the next edge). It never begins before the
// previous junction was crossed, nor before a lane change on the approach edge is finished.
// A lane change of the path (to reach the junction's lane) has its own command, change lane
// left / right (CARLA's CHANGELANELEFT / CHANGELANERIGHT), from kChangeLeadM before the change
// begins (never before the edge begins, i.e. the previous junction was crossed) until it is
// finished. Everywhere else the command is follow-lane.
// Which: only junctions where the route has a choice (the approach edge leads to more than
// one edge, U-turns left out) get a command; a node where the road only continues (a bend
// drawn as two edges, the hand-built tracks' joints) stays follow-lane. The direction comes
// from the geometry: the heading of the route's incoming lane over its last kCommandHeadingM
// against the heading of the outgoing lane over its first kCommandHeadingM (chords, so a
// short kinked last segment of an OSM lane does not decide it); |turn| < kStraightMaxRad is
// straight, else left (positive, counter-clockwise) or right. SUMO's own link direction is
// not used: it is not read back by World, netconvert classifies with its own angles and
// junction shapes (which differ between netgenerate and OSM imports), and what the camera
// sees is the lanes' geometry.

#include <cstdint>
#include <string>
#include <vector>

#include "drive/world/route_planner.h"

namespace alvinn::drive {

// The command codes, as stored in episode files (dataset `commands`, uint8) and given to
// networks (one-hot, index = code). Files written before commands existed read as
// kFollowLane. Codes 4 and 5 (the lane changes) came later: a model of 4 command categories
// (made before them) is given follow-lane for them (command_for_categories), which is what it
// heard on those stretches when it was trained.
enum class RouteCommand : std::uint8_t {
  kFollowLane = 0,
  kLeft = 1,
  kRight = 2,
  kStraight = 3,
  kChangeLeft = 4,
  kChangeRight = 5,
};
inline constexpr int kRouteCommandCount = 6;
inline constexpr int kJunctionCommandCount = 4;  // the codes before the lane changes (0..3)

// "follow", "left", "right", "straight", "change_left", "change_right" ("?" out of range).
const char* route_command_name(std::uint8_t code);

// The code a model with `categories` command categories (kJunctionCommandCount or
// kRouteCommandCount) is given for `code`: a code it does not know is follow-lane.
std::uint8_t command_for_categories(std::uint8_t code, int categories);

inline constexpr double kCommandLeadM = 40.0;      // [m] before the stop line
inline constexpr double kChangeLeadM = 10.0;       // [m] before a lane change begins
inline constexpr double kCommandHeadingM = 10.0;   // [m] chord for the lanes' headings
inline constexpr double kStraightMaxRad = 0.5236;  // [rad] 30 degrees

// The turn [rad, + = left] from lane `in` (at its end) to lane `out` (at its start), from
// chords over the last/first `chord_m` of their shapes.
double lane_turn_rad(const LaneGeometry& in, const LaneGeometry& out,
                     double chord_m = kCommandHeadingM);

// Classifies a turn angle [rad] as left / right / straight (never follow-lane).
RouteCommand command_for_turn(double turn_rad);

// Where on the planned path a place lies, for counting interventions by it (EpisodeMetrics):
// inside a junction's command window (a turn, or straight across), in a lane-change stretch
// of the path, or plain lane following, on a curve or a straight by the path's curvature.
// A window and a stretch are given a tail of kPlaceTailM after their end (a reset just after
// the junction or the change still belongs to it, as drive/episodes' missed turns do).
enum class RoutePlace : std::uint8_t {
  kTurn = 0,          // a command window whose command is left or right
  kJunctionStraight,  // a command window whose command is straight
  kLaneChange,        // a lane change of the path (RouteLeg::change_begin_m .. change_end_m)
  kCurve,             // lane following where the path's |curvature| >= kPlaceCurveMinPerM
  kStraightRoad,      // lane following elsewhere
};
inline constexpr int kRoutePlaceCount = 5;
inline constexpr double kPlaceTailM = 10.0;         // [m]
inline constexpr double kPlaceCurveMinPerM = 0.01;  // [1/m] radius 100 m or less

// "turn", "junction_straight", "lane_change", "curve", "straight_road" ("?" out of range).
const char* route_place_name(RoutePlace p);

// A lane change of the planned path: from the entry to the exit lane of one edge.
struct LaneChangeStretch {
  double s_begin_m = 0;  // [m] arc length on the route's Path where the change begins
  double s_end_m = 0;    // [m] where it is finished
  bool left = false;     // towards a lane further left (a higher SUMO lane index)
  int lanes = 1;         // how many lanes it crosses
  std::string edge;
};

// One junction of the route that carries a command (or, in change_windows(), a lane change:
// from_edge = to_edge = its edge, turn_rad 0).
struct CommandWindow {
  double s_begin_m = 0;  // [m] arc length on the route's Path where the command starts
  double s_end_m = 0;    // [m] where the junction has been crossed (the next edge begins)
  RouteCommand command = RouteCommand::kFollowLane;
  double turn_rad = 0;  // [rad] the geometric turn it was classified from
  std::string from_edge, to_edge;
};

// The commands along one planned route: the windows in path order (they do not overlap).
// Built once per episode; lookups do not allocate.
class RouteCommands {
 public:
  RouteCommands() = default;
  // From the legs of route_path_with_lanes() on graph `g` (which must be the one it planned on).
  RouteCommands(const RoadGraph& g, const RoutePath& route);

  const std::vector<CommandWindow>& windows() const { return windows_; }
  // The lane changes' command windows (kChangeLeft / kChangeRight), in path order; they
  // overlap neither one another nor the junctions' windows.
  const std::vector<CommandWindow>& change_windows() const { return change_windows_; }
  // The command at arc length s [m] (of the car's front bumper on the path).
  RouteCommand at(double s_m) const;
  // The path's lane changes in path order (they do not overlap).
  const std::vector<LaneChangeStretch>& lane_changes() const { return changes_; }
  // The place at arc length s [m] where the path's |curvature| is `abs_curvature_per_m`.
  RoutePlace place_at(double s_m, double abs_curvature_per_m) const;

 private:
  std::vector<CommandWindow> windows_;
  std::vector<LaneChangeStretch> changes_;
  std::vector<CommandWindow> change_windows_;
};

}  // namespace alvinn::drive
