#include "drive/world/link_query.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <limits>

#include "common/error.h"
#include "drive/world/world.h"

namespace alvinn::drive {
namespace {

constexpr const char* kEgoId = "ego";  // as drive::World names it

bool is_red(char c) { return c == 'r' || c == 'u'; }
bool yields(char c) { return c == 'g' || c == 'm' || c == '=' || c == 's' || c == 'w'; }

}  // namespace

LinkStatus query_link(const World& world, const std::string& from_lane, const std::string& to_lane,
                      double yield_horizon_s) {
  (void)world;  // proof that SUMO is running in this process
  LinkStatus out;
  try {
    std::string via;
    for (const auto& c : libsumo::Lane::getLinks(from_lane)) {
      if (c.approachedLane != to_lane) continue;
      out.found = true;
      out.state = c.state.empty() ? '?' : c.state[0];
      via = c.approachedInternal;
      break;
    }
    if (!out.found) return out;
    out.red = is_red(out.state);
    out.must_yield = yields(out.state);
    out.signalled = std::string("GgyruoO").find(out.state) != std::string::npos;
    if (!out.must_yield) return out;

    // Priority vehicles already crossing our path inside the junction.
    if (!via.empty()) {
      for (const auto& foe_lane : libsumo::Lane::getInternalFoes(via)) {
        for (const auto& id : libsumo::Lane::getLastStepVehicleIDs(foe_lane)) {
          if (id == kEgoId) continue;
          out.foe_id = id;
          out.foe_eta_s = 0;
          return out;
        }
      }
    }
    // Priority vehicles about to enter it.
    double best = std::numeric_limits<double>::infinity();
    for (const auto& foe_lane : libsumo::Lane::getFoes(from_lane, to_lane)) {
      const double len = libsumo::Lane::getLength(foe_lane);
      for (const auto& id : libsumo::Lane::getLastStepVehicleIDs(foe_lane)) {
        if (id == kEgoId) continue;
        const double v = libsumo::Vehicle::getSpeed(id);
        if (v < 0.5) continue;  // waiting: it is not coming
        const double eta = std::max(0.0, len - libsumo::Vehicle::getLanePosition(id)) / v;
        if (eta <= yield_horizon_s && eta < best) {
          best = eta;
          out.foe_id = id;
          out.foe_eta_s = eta;
        }
      }
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("SUMO lane " + from_lane, std::string("reading its connections: ") + e.what());
  }
  return out;
}

}  // namespace alvinn::drive
