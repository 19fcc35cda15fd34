#include "drive/episodes/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "common/json_whole.h"
#include "common/text_file.h"

namespace alvinn::drive {
namespace {

using nlohmann::json;

}  // namespace

const FolderKind kDriveRunFolder = {
    "an alvinn drive run", "stats.json",
    // stats.json's keys are sorted: every one written starts with the aggregate's metrics.
    [](const std::filesystem::path& p) {
      return file_head(p, 64).starts_with("{\n  \"aggregate\": {\n    \"autonomy_pct\"");
    },
    [](std::string_view name) {
      if (name == "stats.json" || name == "network.net.xml") return true;
      for (std::string_view ext : {".csv", ".fcd.xml"}) {
        if (!name.starts_with("episode_") || !name.ends_with(ext)) continue;
        const std::string_view digits = name.substr(8, name.size() - 8 - ext.size());
        if (name.size() > 8 + ext.size() &&
            digits.find_first_not_of("0123456789") == std::string_view::npos)
          return true;
      }
      return false;
    }};

json metrics_to_json(const EpisodeMetrics& m) {
  json j{{"km", m.km()},
              {"distance_m", m.distance_m},
              {"elapsed_s", m.elapsed_s},
              {"interventions", m.interventions},
              {"interventions_per_km", m.interventions_per_km()},
              {"autonomy_pct", m.autonomy_pct()},
              {"collisions", m.collisions},
              {"lane_departures", m.lane_departures},
              {"mean_abs_offset_m", m.mean_abs_offset_m()},
              {"max_abs_offset_m", m.max_abs_offset_m},
              {"sum_abs_offset_m", m.sum_abs_offset_m},
              {"steps", m.steps},
              {"expert_steps", m.expert_steps},
              {"mean_traffic_vehicles", m.mean_traffic_vehicles()},
              {"sum_traffic_vehicles", m.sum_traffic_vehicles},
              {"min_leader_gap_m", m.min_leader_gap_m},
              {"pilotnet_autonomy_pct", m.pilotnet_autonomy_pct()},
              {"collisions_vehicle", m.collisions},
              {"red_lights", m.red_lights},
              {"yield_failures", m.yield_failures},
              {"missed_turns", m.missed_turns},
              {"junction_turns", m.junction_turns},
              {"missed_junction_turns", m.missed_junction_turns},
              {"interventions_turn", m.interventions_turn},
              {"interventions_junction_straight", m.interventions_junction_straight},
              {"interventions_lane_change", m.interventions_lane_change},
              {"interventions_curve", m.interventions_curve},
              {"interventions_straight_road", m.interventions_straight_road},
              {"off_road", m.off_road},
              {"off_road_m", m.off_road_m},
              {"episodes", m.episodes},
              {"stuck_episodes", m.stuck_episodes},
              {"unfinished_episodes", m.unfinished_episodes},
              {"traffic_removed", m.traffic_removed},
              {"route_completion", m.route_completion()},
              {"sum_route_completion", m.sum_route_completion},
              {"unfinished_charged_s", m.unfinished_charged_s}};
  // Only when there was one (absent = none, and in files written before it existed).
  if (m.first_intervention_m >= 0) j["first_intervention_m"] = m.first_intervention_m;
  return j;
}

EpisodeMetrics metrics_from_json(const json& j) {
  EpisodeMetrics m;
  m.distance_m = j.at("distance_m").get<double>();
  m.elapsed_s = j.at("elapsed_s").get<double>();
  m.interventions = json_whole<int>(j, "interventions");
  m.collisions = json_whole<int>(j, "collisions");
  m.lane_departures = json_whole<int>(j, "lane_departures");
  m.sum_abs_offset_m = j.at("sum_abs_offset_m").get<double>();
  m.max_abs_offset_m = j.at("max_abs_offset_m").get<double>();
  m.steps = json_whole<std::int64_t>(j, "steps");
  m.expert_steps = json_whole<std::int64_t>(j, "expert_steps");
  if (j.contains("sum_traffic_vehicles"))
    m.sum_traffic_vehicles = j.at("sum_traffic_vehicles").get<double>();
  if (j.contains("min_leader_gap_m")) m.min_leader_gap_m = j.at("min_leader_gap_m").get<double>();
  // The infraction and ending fields are optional too (files written before them).
  const auto count = [&](const char* key, int& out) {
    if (j.contains(key)) out = json_whole<int>(j, key);
  };
  const auto real = [&](const char* key, double& out) {
    if (j.contains(key)) out = j.at(key).get<double>();
  };
  count("red_lights", m.red_lights);
  count("yield_failures", m.yield_failures);
  count("missed_turns", m.missed_turns);
  count("junction_turns", m.junction_turns);
  count("missed_junction_turns", m.missed_junction_turns);
  count("interventions_turn", m.interventions_turn);
  count("interventions_junction_straight", m.interventions_junction_straight);
  count("interventions_lane_change", m.interventions_lane_change);
  count("interventions_curve", m.interventions_curve);
  count("interventions_straight_road", m.interventions_straight_road);
  count("off_road", m.off_road);
  real("off_road_m", m.off_road_m);
  count("episodes", m.episodes);
  count("stuck_episodes", m.stuck_episodes);
  count("unfinished_episodes", m.unfinished_episodes);
  count("traffic_removed", m.traffic_removed);
  real("sum_route_completion", m.sum_route_completion);
  real("unfinished_charged_s", m.unfinished_charged_s);
  real("first_intervention_m", m.first_intervention_m);
  return m;
}

namespace {

// One field of metrics_from_json_checked: a number in [lo, max] (whole when `whole`).
template <class T>
void checked_field(const json& j, const char* key, T& out, double max, bool whole, bool required,
                   const std::string& where, Problems& p, double lo = 0) {
  if (!j.is_object() || !j.contains(key)) {
    if (required) p.add(where + "." + key + ": missing");
    return;
  }
  const json& v = j.at(key);
  const bool kind = whole ? v.is_number_integer() : v.is_number();
  const double d = v.is_number() ? v.get<double>() : -1;
  if (!kind || !(d >= lo && d <= max)) {
    p.add(where + "." + key + ": " + v.dump() + " is not " +
          (whole ? "a whole number" : "a number") + " in [" +
          std::to_string(static_cast<long long>(lo)) + ", " +
          std::to_string(static_cast<long long>(max)) + "]");
    return;
  }
  out = whole ? static_cast<T>(v.get<std::int64_t>()) : static_cast<T>(d);
}

}  // namespace

EpisodeMetrics metrics_from_json_checked(const json& j, const std::string& where, Problems& p) {
  EpisodeMetrics m;
  constexpr double kBig = 1e12;  // beyond any honest sum of one episode
  checked_field(j, "distance_m", m.distance_m, kBig, false, true, where, p);
  checked_field(j, "elapsed_s", m.elapsed_s, kBig, false, true, where, p);
  checked_field(j, "interventions", m.interventions, 1e9, true, true, where, p);
  checked_field(j, "collisions", m.collisions, 1e9, true, true, where, p);
  checked_field(j, "lane_departures", m.lane_departures, 1e9, true, true, where, p);
  checked_field(j, "sum_abs_offset_m", m.sum_abs_offset_m, kBig, false, true, where, p);
  checked_field(j, "max_abs_offset_m", m.max_abs_offset_m, kBig, false, true, where, p);
  checked_field(j, "steps", m.steps, kBig, true, true, where, p);
  checked_field(j, "expert_steps", m.expert_steps, kBig, true, true, where, p);
  checked_field(j, "sum_traffic_vehicles", m.sum_traffic_vehicles, kBig, false, false, where, p);
  // Negative when a leader's body overlapped the ego's along the lane (a car cutting in
  // beside it, or a collision): a real value, not a broken file.
  checked_field(j, "min_leader_gap_m", m.min_leader_gap_m, kBig, false, false, where, p, -kBig);
  // Optional (results files written before they existed): absent means none.
  checked_field(j, "red_lights", m.red_lights, 1e9, true, false, where, p);
  checked_field(j, "yield_failures", m.yield_failures, 1e9, true, false, where, p);
  checked_field(j, "missed_turns", m.missed_turns, 1e9, true, false, where, p);
  checked_field(j, "junction_turns", m.junction_turns, 1e9, true, false, where, p);
  checked_field(j, "missed_junction_turns", m.missed_junction_turns, 1e9, true, false, where, p);
  checked_field(j, "interventions_turn", m.interventions_turn, 1e9, true, false, where, p);
  checked_field(j, "interventions_junction_straight", m.interventions_junction_straight, 1e9, true,
                false, where, p);
  checked_field(j, "interventions_lane_change", m.interventions_lane_change, 1e9, true, false,
                where, p);
  checked_field(j, "interventions_curve", m.interventions_curve, 1e9, true, false, where, p);
  checked_field(j, "interventions_straight_road", m.interventions_straight_road, 1e9, true, false,
                where, p);
  checked_field(j, "off_road", m.off_road, 1e9, true, false, where, p);
  checked_field(j, "off_road_m", m.off_road_m, kBig, false, false, where, p);
  checked_field(j, "episodes", m.episodes, 1e9, true, false, where, p);
  checked_field(j, "stuck_episodes", m.stuck_episodes, 1e9, true, false, where, p);
  checked_field(j, "unfinished_episodes", m.unfinished_episodes, 1e9, true, false, where, p);
  checked_field(j, "traffic_removed", m.traffic_removed, 1e9, true, false, where, p);
  checked_field(j, "sum_route_completion", m.sum_route_completion, 1e9, false, false, where, p);
  checked_field(j, "unfinished_charged_s", m.unfinished_charged_s, kBig, false, false, where, p);
  checked_field(j, "first_intervention_m", m.first_intervention_m, kBig, false, false, where, p);
  if (m.first_intervention_m >= 0 &&
      (m.interventions == 0 || m.first_intervention_m > m.distance_m)) {
    p.add(where + ".first_intervention_m: " + std::to_string(m.first_intervention_m) +
          " without an intervention, or beyond the distance driven");
  }
  if (m.sum_route_completion > m.episodes) {
    p.add(where + ".sum_route_completion: " + std::to_string(m.sum_route_completion) +
          " is more than its " + std::to_string(m.episodes) + " episodes");
  }
  if (m.stuck_episodes > m.unfinished_episodes || m.unfinished_episodes > m.episodes) {
    p.add(where + ": stuck_episodes <= unfinished_episodes <= episodes does not hold");
  }
  if (m.missed_junction_turns > m.junction_turns ||
      m.missed_junction_turns > m.missed_turns) {
    p.add(where + ".missed_junction_turns: " + std::to_string(m.missed_junction_turns) +
          " is more than its junction_turns or missed_turns");
  }
  if (m.interventions_by_place() > m.interventions) {
    p.add(where + ": the interventions by place (" + std::to_string(m.interventions_by_place()) +
          ") are more than its " + std::to_string(m.interventions) + " interventions");
  }
  if (m.expert_steps > m.steps) {
    p.add(where + ".expert_steps: " + std::to_string(m.expert_steps) + " is more than its " +
          std::to_string(m.steps) + " steps");
  }
  return m;
}

bool same_metrics(const EpisodeMetrics& a, const EpisodeMetrics& b) {
  const auto bits = [](double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    return u;
  };
  return bits(a.distance_m) == bits(b.distance_m) && bits(a.elapsed_s) == bits(b.elapsed_s) &&
         a.interventions == b.interventions && a.collisions == b.collisions &&
         a.lane_departures == b.lane_departures &&
         bits(a.sum_abs_offset_m) == bits(b.sum_abs_offset_m) &&
         bits(a.max_abs_offset_m) == bits(b.max_abs_offset_m) && a.steps == b.steps &&
         a.expert_steps == b.expert_steps &&
         bits(a.sum_traffic_vehicles) == bits(b.sum_traffic_vehicles) &&
         bits(a.min_leader_gap_m) == bits(b.min_leader_gap_m) &&
         (a.episodes == 0 || same_infractions(a, b));
}

bool same_infractions(const EpisodeMetrics& a, const EpisodeMetrics& b) {
  const auto bits = [](double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    return u;
  };
  return a.red_lights == b.red_lights &&
         a.yield_failures == b.yield_failures && a.missed_turns == b.missed_turns &&
         a.junction_turns == b.junction_turns &&
         a.missed_junction_turns == b.missed_junction_turns &&
         // Results written before the places have none: compared only when `a` has them.
         (a.interventions_by_place() == 0 ||
          (a.interventions_turn == b.interventions_turn &&
           a.interventions_junction_straight == b.interventions_junction_straight &&
           a.interventions_lane_change == b.interventions_lane_change &&
           a.interventions_curve == b.interventions_curve &&
           a.interventions_straight_road == b.interventions_straight_road)) &&
         a.off_road == b.off_road && bits(a.off_road_m) == bits(b.off_road_m) &&
         a.episodes == b.episodes && a.stuck_episodes == b.stuck_episodes &&
         a.unfinished_episodes == b.unfinished_episodes &&
         bits(a.sum_route_completion) == bits(b.sum_route_completion) &&
         bits(a.unfinished_charged_s) == bits(b.unfinished_charged_s) &&
         // Results written before the field have none: compared only when `a` has one.
         (a.first_intervention_m < 0 ||
          bits(a.first_intervention_m) == bits(b.first_intervention_m));
}

json read_json_file(const std::filesystem::path& file) {
  const std::string text = read_text_file(file);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw Error(file.string(), std::string("malformed JSON: ") + e.what());
  }
}

std::string intervention_places_text(const EpisodeMetrics& m) {
  if (m.interventions == 0) return "";
  std::string t = "turn " + std::to_string(m.interventions_turn) + ", junction straight " +
                  std::to_string(m.interventions_junction_straight) + ", lane change " +
                  std::to_string(m.interventions_lane_change) + ", curve " +
                  std::to_string(m.interventions_curve) + ", straight road " +
                  std::to_string(m.interventions_straight_road);
  const int unplaced = m.interventions - m.interventions_by_place();
  if (unplaced > 0) t += "; " + std::to_string(unplaced) + " not placed";
  return t;
}

void accumulate(EpisodeMetrics& total, const EpisodeMetrics& m) {
  total.distance_m += m.distance_m;
  total.elapsed_s += m.elapsed_s;
  total.interventions += m.interventions;
  total.collisions += m.collisions;
  total.lane_departures += m.lane_departures;
  total.sum_abs_offset_m += m.sum_abs_offset_m;
  total.max_abs_offset_m = std::max(total.max_abs_offset_m, m.max_abs_offset_m);
  total.steps += m.steps;
  total.expert_steps += m.expert_steps;
  total.sum_traffic_vehicles += m.sum_traffic_vehicles;
  total.min_leader_gap_m = std::min(total.min_leader_gap_m, m.min_leader_gap_m);
  total.red_lights += m.red_lights;
  total.yield_failures += m.yield_failures;
  total.missed_turns += m.missed_turns;
  total.junction_turns += m.junction_turns;
  total.missed_junction_turns += m.missed_junction_turns;
  total.interventions_turn += m.interventions_turn;
  total.interventions_junction_straight += m.interventions_junction_straight;
  total.interventions_lane_change += m.interventions_lane_change;
  total.interventions_curve += m.interventions_curve;
  total.interventions_straight_road += m.interventions_straight_road;
  total.off_road += m.off_road;
  total.off_road_m += m.off_road_m;
  total.episodes += m.episodes;
  total.stuck_episodes += m.stuck_episodes;
  total.unfinished_episodes += m.unfinished_episodes;
  total.traffic_removed += m.traffic_removed;
  total.sum_route_completion += m.sum_route_completion;
  total.unfinished_charged_s += m.unfinished_charged_s;
}

std::string episode_result_to_json(const EpisodeResult& r) {
  json traj = json::array();
  for (const auto& p : r.trajectory) {
    traj.push_back({p.time_s, p.x_m, p.y_m, p.heading_rad, p.speed_mps, p.curvature_per_m,
                    p.expert_curvature_per_m, p.lateral_offset_m, static_cast<int>(p.who),
                    p.intervention ? 1 : 0});
  }
  json j{{"metrics", metrics_to_json(r.metrics)},
         {"end_reason", r.end_reason},
         {"end_detail", r.end_detail},
         {"infractions", r.infractions},
         {"policy", r.policy},
         {"route_length_m", r.route_length_m},
         {"trajectory", std::move(traj)}};
  return j.dump();
}

EpisodeResult episode_result_from_json(const std::string& text) {
  try {
    const json j = json::parse(text);
    EpisodeResult r;
    r.metrics = metrics_from_json(j.at("metrics"));
    r.end_reason = j.at("end_reason").get<std::string>();
    r.end_detail = j.at("end_detail").get<std::string>();
    r.infractions = j.at("infractions").get<std::vector<std::string>>();
    r.policy = j.at("policy").get<std::string>();
    r.route_length_m = j.at("route_length_m").get<double>();
    for (const auto& p : j.at("trajectory")) {
      r.trajectory.push_back({p[0].get<double>(), p[1].get<double>(), p[2].get<double>(),
                              p[3].get<double>(), p[4].get<double>(), p[5].get<double>(),
                              p[6].get<double>(), p[7].get<double>(),
                              static_cast<Driver>(p[8].get<int>()), p[9].get<int>() != 0});
    }
    return r;
  } catch (const std::exception& e) {  // nlohmann's, and json_whole's range_error
    throw Error("worker", std::string("malformed episode result: ") + e.what());
  }
}

EpisodeMetrics aggregate(const std::vector<EpisodeOutcome>& outcomes) {
  EpisodeMetrics a;
  for (const auto& o : outcomes)
    if (o.ok) accumulate(a, o.result.metrics);
  return a;
}

std::string run_stats_json(const std::string& scenario, const std::string& policy,
                           std::uint64_t seed, int workers,
                           const std::vector<EpisodeOutcome>& outcomes) {
  json eps = json::array();
  int failed = 0;
  for (const auto& o : outcomes) {
    json e{{"index", o.index},
           {"seed", o.seed},
           {"ok", o.ok},
           {"attempts", o.attempts},
           {"failures", o.failures}};
    if (o.ok) {
      e["metrics"] = metrics_to_json(o.result.metrics);
      e["end_reason"] = o.result.end_reason;
      e["end_detail"] = o.result.end_detail;
      e["infractions"] = o.result.infractions;
      e["route_length_m"] = o.result.route_length_m;
    } else {
      ++failed;
    }
    eps.push_back(std::move(e));
  }
  json j{{"scenario", scenario},
         {"policy", policy},
         {"seed", seed},
         {"workers", workers},
         {"episodes", std::move(eps)},
         {"failed_episodes", failed},
         {"aggregate", metrics_to_json(aggregate(outcomes))}};
  return j.dump(2) + "\n";
}

void write_trajectory_csv(const std::vector<TrajectoryPoint>& t, const std::string& path) {
  std::ostringstream o;
  o << "time_s,x_m,y_m,heading_rad,speed_mps,curvature_per_m,expert_curvature_per_m,"
       "lateral_offset_m,who,intervention\n";
  char buf[512];
  for (const auto& p : t) {
    std::snprintf(buf, sizeof buf, "%.3f,%.4f,%.4f,%.6f,%.4f,%.6f,%.6f,%.4f,%s,%d\n", p.time_s,
                  p.x_m, p.y_m, p.heading_rad, p.speed_mps, p.curvature_per_m,
                  p.expert_curvature_per_m, p.lateral_offset_m, driver_name(p.who),
                  p.intervention ? 1 : 0);
    o << buf;
  }
  write_file_atomically(path, o.str());
}

void write_trajectory_fcd(const std::vector<TrajectoryPoint>& t, double front_offset_m,
                          const std::string& path) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fcd-export>\n";
  char buf[512];
  for (const auto& p : t) {
    const double fx = p.x_m + front_offset_m * std::cos(p.heading_rad);
    const double fy = p.y_m + front_offset_m * std::sin(p.heading_rad);
    double angle = std::fmod(90.0 - p.heading_rad * 180.0 / M_PI, 360.0);
    if (angle < 0) angle += 360.0;
    std::snprintf(buf, sizeof buf,
                  "  <timestep time=\"%.2f\">\n    <vehicle id=\"ego\" x=\"%.2f\" y=\"%.2f\" "
                  "angle=\"%.2f\" type=\"alvinn_ego\" speed=\"%.2f\"/>\n  </timestep>\n",
                  p.time_s, fx, fy, angle, p.speed_mps);
    o << buf;
  }
  o << "</fcd-export>\n";
  write_file_atomically(path, o.str());
}

}  // namespace alvinn::drive
