#include "drive/world/signals.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <vector>

#include "common/error.h"
#include "drive/world/world.h"

namespace alvinn::drive {
namespace {

constexpr const char* kEgoId = "ego";  // World's SUMO id of the ego
constexpr double kMovingMps = 0.3;     // [m/s] slower than this a foe is not approaching

}  // namespace

bool is_stop_signal(char s) { return s == 'r' || s == 'u' || s == 'y'; }

bool is_red(char s) { return s == 'r' || s == 'u'; }

bool must_yield(char s) {
  return s == 'm' || s == 'g' || s == 'o' || s == '=' || s == 's' || s == 'w';
}

LinkStatus link_status(const World& world, const std::string& from_lane,
                       const std::string& to_lane, bool with_foes, double range_m) {
  LinkStatus out;
  try {
    std::string via;
    for (const libsumo::TraCIConnection& c : libsumo::Lane::getLinks(from_lane)) {
      if (c.approachedLane != to_lane) continue;
      out.state = c.state.empty() ? '?' : c.state[0];
      via = c.approachedInternal;
      break;
    }
    if (!with_foes || out.state == '?') return out;
    // SUMO names a foe lane once per conflicting link: look at each once.
    std::vector<std::string> foes = libsumo::Lane::getFoes(from_lane, to_lane);
    std::sort(foes.begin(), foes.end());
    foes.erase(std::unique(foes.begin(), foes.end()), foes.end());
    for (const std::string& lane : foes) {
      const double length = libsumo::Lane::getLength(lane);
      for (const std::string& id : libsumo::Lane::getLastStepVehicleIDs(lane)) {
        if (id == kEgoId) continue;
        const double d = length - libsumo::Vehicle::getLanePosition(id);
        const double v = libsumo::Vehicle::getSpeed(id);
        if (d > range_m || v < kMovingMps) continue;
        const double t = std::max(0.0, d) / v;
        if (t < out.foe_arrival_s) {
          out.foe_arrival_s = t;
          out.foe_distance_m = d;
          out.foe_id = id;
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
