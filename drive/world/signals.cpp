#include "drive/world/signals.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "common/error.h"
#include "drive/world/route_planner.h"
#include "drive/world/world.h"

namespace alvinn::drive {
namespace {

constexpr const char* kEgoId = "ego";  // World's SUMO id of the ego
constexpr double kMovingMps = 0.3;     // [m/s] slower than this a foe is not approaching

// [s] time to cover `d` [m] from speed `v` accelerating at `a` up to `v_max` [m/s].
double time_accelerating(double d, double v, double a, double v_max) {
  if (d <= 0) return 0;
  if (v >= v_max) return d / std::max(v, 0.1);
  const double d_acc = (v_max * v_max - v * v) / (2 * a);
  if (d <= d_acc) return (std::sqrt(v * v + 2 * a * d) - v) / a;
  return (v_max - v) / a + (d - d_acc) / v_max;
}

// A vehicle `d` m before its link at speed v [m/s]: its arrival if it sped up (when it moves,
// or waits near its line and waiting ones count) and, when it moves, at its speed. The
// speed limit [m/s] is asked for only when needed.
template <class SpeedLimit>
void note_approach(LinkStatus& out, const std::string& id, double d, double v,
                   bool waiting_counts, SpeedLimit speed_limit) {
  if (v >= kMovingMps || (waiting_counts && d <= kWaitingFoeRangeM)) {
    const double ta =
        time_accelerating(std::max(0.0, d), v, kFoeAccelMps2, std::max(speed_limit(), v));
    out.foe_arrival_accel_s = std::min(out.foe_arrival_accel_s, ta);
  }
  if (v < kMovingMps) return;
  const double t = std::max(0.0, d) / v;
  if (t < out.foe_arrival_s) {
    out.foe_arrival_s = t;
    out.foe_distance_m = d;
    out.foe_id = id;
  }
}

}  // namespace

bool is_stop_signal(char s) { return s == 'r' || s == 'u' || s == 'y'; }

bool is_red(char s) { return s == 'r' || s == 'u'; }

bool must_yield(char s) {
  return s == 'm' || s == 'g' || s == 'o' || s == '=' || s == 's' || s == 'w' || s == 'Z';
}

bool is_stop_sign(char s) { return s == 's' || s == 'w'; }

LinkStatus link_status(const World& world, const std::string& from_lane,
                       const std::string& to_lane, bool with_foes, double range_m,
                       double turn_rad) {
  LinkStatus out;
  try {
    std::string via;
    for (const libsumo::TraCIConnection& c : libsumo::Lane::getLinks(from_lane)) {
      if (c.approachedLane != to_lane) continue;
      out.state = c.state.empty() ? '?' : c.state[0];
      via = c.approachedInternal;
      break;
    }
    if (out.state == 'y') {
      // The ego's next light that shows amber now (SUMO holds the ego on its lane, before
      // the link, until it is across).
      std::vector<libsumo::TraCINextTLSData> next;
      try {
        next = libsumo::Vehicle::getNextTLS(kEgoId);
      } catch (const std::exception&) {
        next.clear();  // no ego in SUMO (a world driven without one): not known
      }
      for (const auto& tls : next) {
        if (tls.state != 'y') continue;
        out.switch_in_s = std::max(
            0.0, libsumo::TrafficLight::getNextSwitch(tls.id) - libsumo::Simulation::getTime());
        break;
      }
    }
    if (!with_foes || out.state == '?') return out;
    // SUMO names a foe lane once per conflicting link: look at each once.
    std::vector<std::string> foes = libsumo::Lane::getFoes(from_lane, to_lane);
    std::sort(foes.begin(), foes.end());
    foes.erase(std::unique(foes.begin(), foes.end()), foes.end());
    const bool waiting_foes_count = out.state == 'm' || out.state == 's' || out.state == 'o';
    for (const std::string& lane : foes) {
      const double length = libsumo::Lane::getLength(lane);
      double v_max = -1;  // the lane's speed limit, read when needed
      for (const std::string& id : libsumo::Lane::getLastStepVehicleIDs(lane)) {
        if (id == kEgoId) continue;
        const double d = length - libsumo::Vehicle::getLanePosition(id);
        if (d > range_m) continue;
        note_approach(out, id, d, libsumo::Vehicle::getSpeed(id), waiting_foes_count, [&] {
          if (v_max < 0) v_max = libsumo::Lane::getMaxSpeed(lane);
          return v_max;
        });
      }
    }
    // Merging: at a give-way line ('m', 's') a vehicle from another road on an unsignalled
    // link into another lane of the ego's next edge counts as a foe too. SUMO does not
    // make those links foes, but its cars change lanes at once on the new edge, where the
    // ego (held on its own lane until its rear is across) is not seen yet. One on a link
    // that gives way itself counts only while it moves (waiting, it waits for others).
    if (out.state == 'm' || out.state == 's') {
      const LaneGeometry* to = world.graph().lane(to_lane);
      const LaneGeometry* from = world.graph().lane(from_lane);
      if (to && from) {
        for (const World::LinkRef& k : world.links_into_edge(to->edge_id)) {
          if (k.to->id == to_lane || k.from->edge_id == from->edge_id || k.from->internal) continue;
          if (k.link->signalled) continue;
          const bool waiting_counts = !k.link->yields;
          for (const std::string& id : libsumo::Lane::getLastStepVehicleIDs(k.from->id)) {
            if (id == kEgoId) continue;
            const double d = k.from->length_m - libsumo::Vehicle::getLanePosition(id);
            if (d > range_m) continue;
            note_approach(out, id, d, libsumo::Vehicle::getSpeed(id), waiting_counts,
                          [&] { return k.from->speed_limit_mps; });
          }
        }
      }
    }
    // The lanes on the inside of the turn, beside the ego's.
    const auto us = from_lane.rfind('_');
    if (std::abs(turn_rad) > kSideTurnRad && us != std::string::npos) {
      const std::string edge = from_lane.substr(0, us);
      const int index = std::atoi(from_lane.c_str() + us + 1);
      const int lanes = libsumo::Edge::getLaneNumber(edge);
      const int step = turn_rad < 0 ? -1 : 1;
      for (int k = index + step; k >= 0 && k < lanes; k += step) {
        const std::string lane = edge + "_" + std::to_string(k);
        const double length = libsumo::Lane::getLength(lane);
        for (const std::string& id : libsumo::Lane::getLastStepVehicleIDs(lane)) {
          const double d = length - libsumo::Vehicle::getLanePosition(id);
          const double v = libsumo::Vehicle::getSpeed(id);
          if (d > range_m || v < kMovingMps) continue;
          const double t = std::max(0.0, d) / v;
          if (t < out.side_arrival_s) {
            out.side_arrival_s = t;
            out.side_id = id;
          }
        }
      }
    }
    if (!via.empty()) {
      for (const std::string& lane : libsumo::Lane::getInternalFoes(via)) {
        for (const std::string& id : libsumo::Lane::getLastStepVehicleIDs(lane)) {
          if (id == kEgoId || out.foe_in_junction) continue;
          out.foe_in_junction = true;
          out.foe_id = id;
        }
      }
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(world.source_file(), std::string("cannot read the link from lane '") + from_lane +
                            "' to '" + to_lane + "': " + e.what());
  }
  return out;
}

}  // namespace alvinn::drive
