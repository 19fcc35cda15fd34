#include "drive/dagger/run_folder.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/json_whole.h"
#include "common/text_file.h"
#include "drive/episodes/stats.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace alvinn::drive {
namespace {

json brief(const EpisodeMetrics& m) {
  json j = {{"km", m.km()},
            {"interventions", m.interventions},
            {"interventions_per_km", m.interventions_per_km()},
            {"autonomy_pct", m.autonomy_pct()},
            {"mean_abs_offset_m", m.mean_abs_offset_m()},
            {"junction_turns", m.junction_turns},
            {"route_completion", m.route_completion()},
            {"interventions_by_place",
             {{"turn", m.interventions_turn},
              {"junction_straight", m.interventions_junction_straight},
              {"lane_change", m.interventions_lane_change},
              {"curve", m.interventions_curve},
              {"straight_road", m.interventions_straight_road}}}};
  if (m.junction_turns) j["turn_success"] = m.turn_success();
  return j;
}

// The evaluation's total, and with held-out sets one entry per set (never pooled).
json eval_brief(const EvalSummary& e) {
  json j = brief(e.total);
  const std::vector<SetEval> sets = per_set(e);
  if (sets.size() > 1 || (sets.size() == 1 && !sets[0].name.empty())) {
    json per = json::array();
    for (const auto& s : sets) {
      json b = brief(s.total);
      b["set"] = s.name;
      per.push_back(std::move(b));
    }
    j["sets"] = std::move(per);
  }
  return j;
}

}  // namespace

const FolderKind kDaggerRunFolder = {
    "an alvinn dagger run", "config.toml",
    [](const fs::path& p) { return file_head(p, 27) == "# alvinn dagger experiment "; },
    [](std::string_view n) {
      const bool iteration = n.size() >= 7 && n.starts_with("iter_") &&
                             n.substr(5).find_first_not_of("0123456789") == std::string_view::npos;
      const bool plot = n.starts_with("dagger_") && (n.ends_with(".png") || n.ends_with(".svg"));
      return iteration || plot || n == "config.toml" || n == "scenarios" || n == "bc" ||
             n == "bc_recovery" || n == "mlp" || n == "best.alv" || n == "summary.json" ||
             n == "report.md" || n == "report.html";
    }};

std::string RunFolder::iteration_name(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "iter_%02d", i);
  return b;
}

void RunFolder::create(const DaggerConfig& config, bool replace) const {
  if (fs::exists(this->config()) && !replace) {
    throw Error(dir_.string(),
                finished() ? "holds a finished run; choose another --out (or --resume it to "
                             "reprint, or give --force to replace it whole)"
                           : "holds an unfinished run; continue it with --resume " + dir_.string() +
                                 " (or give --force to replace it whole)");
  }
  std::error_code ec;
  if (claim_output_folder(dir_, kDaggerRunFolder, replace, "--force") == FolderState::kOwnRun) {
    fs::remove_all(dir_, ec);
    if (ec) throw Error(dir_.string(), "cannot remove the earlier run: " + ec.message());
  }
  fs::create_directories(dir_, ec);
  if (ec) throw Error(dir_.string(), "cannot create the run folder: " + ec.message());
  write_file_atomically(this->config(), dagger_config_to_toml(config));
}

bool RunFolder::finished() const { return fs::exists(summary()); }

void RunFolder::remove_stale_temporaries() const {
  alvinn::remove_stale_temporaries(dir_, /*recursive=*/true);
}

bool RunFolder::has_iteration(int i) const { return fs::exists(metrics(i)); }

IterationMetrics RunFolder::read_iteration(int i) const {
  const json j = read_json_file(metrics(i));
  IterationMetrics m;
  try {
    m.iteration = json_whole<int>(j, "iteration");
    m.beta = j.at("beta").get<double>();
    m.new_labels = json_whole<std::size_t>(j, "new_labels");
    m.total_labels = json_whole<std::size_t>(j, "total_labels");
    m.disagreement = j.at("disagreement").get<double>();
    m.stop_reason = j.at("stop_reason").get<std::string>();
  } catch (const Error&) {
    throw;  // a file read inside names itself
  } catch (const std::exception& e) {  // nlohmann's, and json_whole's range_error
    throw Error(metrics(i).string(), std::string("not iteration metrics: ") + e.what());
  }
  const PolicyFiles f = iteration(i);
  m.train = read_train_summary(f.train());
  m.validation = read_eval_summary(f.validation());
  m.heldout = read_eval_summary(f.heldout());
  return m;
}

void RunFolder::write_iteration(const IterationMetrics& m) const {
  const json j = {{"iteration", m.iteration},
                  {"beta", m.beta},
                  {"new_labels", m.new_labels},
                  {"total_labels", m.total_labels},
                  {"disagreement", m.disagreement},
                  {"param_change", m.train.param_change},
                  {"validation", eval_brief(m.validation)},
                  {"heldout", eval_brief(m.heldout)},
                  {"stop_reason", m.stop_reason}};
  write_file_atomically(metrics(m.iteration), j.dump(2) + "\n");
}

void RunFolder::write_summary(const DaggerSummary& s) const {
  json pol = json::array();
  for (const auto& p : s.policies) {
    pol.push_back({{"name", p.name},
                   {"model", p.model},
                   {"labels", p.labels},
                   {"validation", eval_brief(p.validation)},
                   {"heldout", eval_brief(p.heldout)}});
  }
  const json j = {{"iterations", static_cast<int>(s.iterations.size())},
                  {"best_iteration", s.best_iteration},
                  {"seconds_last_invocation", s.seconds},
                  {"policies", pol}};
  write_file_atomically(summary(), j.dump(2) + "\n");
}

DaggerSummary RunFolder::read_summary() const {
  const json j = read_json_file(summary());
  DaggerSummary s;
  try {
    const int k = json_whole<int>(j, "iterations");
    s.best_iteration = json_whole<int>(j, "best_iteration");
    s.seconds = j.at("seconds_last_invocation").get<double>();
    for (int i = 0; i < k; ++i) s.iterations.push_back(read_iteration(i));
    for (const auto& p : j.at("policies")) {
      PolicyResult r;
      r.name = p.at("name").get<std::string>();
      r.model = p.at("model").get<std::string>();
      r.labels = json_whole<std::size_t>(p, "labels");
      const PolicyFiles f{dir_ / fs::path(r.model).parent_path()};
      r.validation = read_eval_summary(f.validation());
      r.heldout = read_eval_summary(f.heldout());
      s.policies.push_back(std::move(r));
    }
  } catch (const Error&) {
    throw;  // a file read inside names itself
  } catch (const std::exception& e) {  // nlohmann's, and json_whole's range_error
    throw Error(summary().string(), std::string("not a run summary: ") + e.what());
  }
  return s;
}

void write_train_summary(const fs::path& file, const TrainSummary& s) {
  const json j = {{"train_samples", s.train_samples},
                  {"validation_samples", s.validation_samples},
                  {"episodes", s.episodes},
                  {"best_epoch", s.best_epoch},
                  {"val_loss", s.val_loss},
                  {"val_within_one_bin", s.val_within_one_bin},
                  {"val_mean_abs_error_per_m", s.val_mean_abs_error_per_m},
                  {"param_change", s.param_change},
                  {"seconds", s.seconds}};
  write_file_atomically(file, j.dump(2) + "\n");
}

TrainSummary read_train_summary(const fs::path& file) {
  const json j = read_json_file(file);
  try {
    TrainSummary s;
    s.train_samples = json_whole<std::size_t>(j, "train_samples");
    s.validation_samples = json_whole<std::size_t>(j, "validation_samples");
    s.episodes = json_whole<std::size_t>(j, "episodes");
    s.best_epoch = json_whole<int>(j, "best_epoch");
    s.val_loss = j.at("val_loss").get<double>();
    s.val_within_one_bin = j.at("val_within_one_bin").get<double>();
    s.val_mean_abs_error_per_m = j.at("val_mean_abs_error_per_m").get<double>();
    s.param_change = j.at("param_change").get<double>();
    s.seconds = j.at("seconds").get<double>();
    return s;
  } catch (const Error&) {
    throw;  // a file read inside names itself
  } catch (const std::exception& e) {  // nlohmann's, and json_whole's range_error
    throw Error(file.string(), std::string("not a training summary: ") + e.what());
  }
}

void write_eval_summary(const fs::path& file, const EvalSummary& s) {
  json j = {{"policy", s.policy}, {"total", metrics_to_json(s.total)}};
  json scen = json::array();
  for (const auto& se : s.scenarios) {
    json eps = json::array();
    for (std::size_t i = 0; i < se.episodes.size(); ++i) {
      json e = metrics_to_json(se.episodes[i]);
      e["seed"] = se.seeds[i];
      eps.push_back(e);
    }
    json sj = {{"scenario", se.scenario}, {"total", metrics_to_json(se.total)}, {"episodes", eps}};
    if (!se.set.empty()) sj["set"] = se.set;
    scen.push_back(std::move(sj));
  }
  j["scenarios"] = scen;
  j["first_episode"] = {{"time_s", s.first_time_s}, {"lateral_offset_m", s.first_offset_m}};
  write_file_atomically(file, j.dump(1) + "\n");
}

EvalSummary read_eval_summary(const fs::path& file) {
  const json j = read_json_file(file);
  try {
    EvalSummary s;
    s.policy = j.at("policy").get<std::string>();
    s.total = metrics_from_json(j.at("total"));
    for (const auto& sj : j.at("scenarios")) {
      ScenarioEval se;
      se.scenario = sj.at("scenario").get<std::string>();
      if (sj.contains("set")) se.set = sj.at("set").get<std::string>();  // absent before sets
      se.total = metrics_from_json(sj.at("total"));
      for (const auto& e : sj.at("episodes")) {
        se.episodes.push_back(metrics_from_json(e));
        se.seeds.push_back(json_whole<std::uint64_t>(e, "seed"));
      }
      s.scenarios.push_back(std::move(se));
    }
    s.first_time_s = j.at("first_episode").at("time_s").get<std::vector<double>>();
    s.first_offset_m = j.at("first_episode").at("lateral_offset_m").get<std::vector<double>>();
    return s;
  } catch (const Error&) {
    throw;  // a file read inside names itself
  } catch (const std::exception& e) {  // nlohmann's, and json_whole's range_error
    throw Error(file.string(), std::string("not an evaluation summary: ") + e.what());
  }
}

}  // namespace alvinn::drive
