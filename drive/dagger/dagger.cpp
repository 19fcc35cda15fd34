#include "drive/dagger/dagger.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "datasets/atomic_file.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "drive/episodes/rollout.h"
#include "nets/bins.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace alvinn::drive {
namespace {

std::string iter_name(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "iter_%02d", i);
  return b;
}

std::string episode_file(int iteration, int scenario, int episode) {
  char b[48];
  std::snprintf(b, sizeof b, "it%02d_s%02d_e%03d.h5", iteration, scenario, episode);
  return b;
}

json read_json(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string(), "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return json::parse(ss.str());
  } catch (const json::exception& e) {
    throw Error(file.string(), std::string("malformed JSON: ") + e.what());
  }
}

json eval_brief(const EvalSummary& e) {
  return {{"km", e.total.km()},
          {"interventions", e.total.interventions},
          {"interventions_per_km", e.total.interventions_per_km()},
          {"autonomy_pct", e.total.autonomy_pct()},
          {"mean_abs_offset_m", e.total.mean_abs_offset_m()}};
}

// Frames (and recovery views) counted in a dataset folder.
std::size_t count_labels(const fs::path& dir, bool with_recovery) {
  std::size_t n = 0;
  for (const auto& e : datasets::read_manifest(dir).episodes) {
    n += e.steps;
    if (with_recovery) n += datasets::read_episode_file(dir / e.file).recovery.count();
  }
  return n;
}

// Share of the learner-driven frames of a folder where the learner was off by > 1 bin.
double disagreement_of(const fs::path& dir) {
  const nets::BinLayout bins;
  std::size_t learner = 0, off = 0;
  for (const auto& me : datasets::read_manifest(dir).episodes) {
    const datasets::Episode e = datasets::read_episode_file(dir / me.file);
    for (std::size_t i = 0; i < e.steps(); ++i) {
      if (e.driver_is_expert[i]) continue;
      ++learner;
      if (std::fabs(e.driver_curvature_per_m[i] - e.expert_curvature_per_m[i]) >
          bins.spacing_per_m())
        ++off;
    }
  }
  return learner ? static_cast<double>(off) / learner : 0.0;
}

// Context shared by the steps of one run.
struct Run {
  const DaggerConfig& c;
  fs::path dir;
  std::vector<Scenario> train, heldout;  // built
  EvalSet validation_set, heldout_set;

  Run(const DaggerConfig& config, fs::path d) : c(config), dir(std::move(d)) {
    const fs::path sdir = dir / "scenarios";
    fs::create_directories(sdir);
    auto build = [&](const std::string& entry) {
      const ScenarioChoice choice = parse_scenario_choice(entry);
      const Scenario s = resolve_scenario(choice.scenario, (sdir / "src").string());
      Scenario built = build_network(s, (sdir / ("net_" + s.name)).string());
      if (choice.lane >= 0) {
        // Same network, another ego lane; the name (reports, episode attributes) says which,
        // without characters that SUMO tools read as host:port in file names.
        built.ego_lane = choice.lane;
        built.name += "-lane" + std::to_string(choice.lane);
      }
      return built;
    };
    for (const auto& n : c.train_scenarios) train.push_back(build(n));
    for (const auto& n : c.heldout_scenarios) heldout.push_back(build(n));
    validation_set.scenarios = train;
    heldout_set.scenarios = heldout.empty() ? train : heldout;
    for (EvalSet* s : {&validation_set, &heldout_set}) {
      s->episodes = c.eval_episodes;
      s->length_m = c.eval_length_m;
      s->traffic = c.traffic_vehicles;
      s->run_seed = c.seed;
      s->workers = c.workers;
    }
    validation_set.purpose = "validation";
    // Without held-out scenarios, the held-out set is the training scenarios on fresh seeds.
    heldout_set.purpose = "heldout";
  }

  // Records `plan` into `data` (skipping what is there); expert or learner per `make`.
  void record(const fs::path& data, const std::vector<PlannedEpisode>& plan,
              const std::string& label, const std::string& model, double beta, int iteration,
              bool recovery) {
    record_episodes(data, plan, c.workers, label, [&](const PlannedEpisode& p) {
      RolloutJob job;
      job.scenario = &train[static_cast<std::size_t>(p.scenario)];
      job.model_file = model;
      job.beta = beta;
      job.length_m = c.episode_length_m;
      job.traffic = c.traffic_vehicles;
      job.dataset_dir = data;
      job.file_name = p.file;
      job.iteration = iteration;
      job.recovery = recovery ? &c.recovery : nullptr;
      return job;
    });
  }

  std::vector<PlannedEpisode> plan_iteration(int it, int first_episode, int episodes) const {
    std::vector<PlannedEpisode> plan;
    for (int s = 0; s < static_cast<int>(train.size()); ++s) {
      for (int e = first_episode; e < first_episode + episodes; ++e) {
        plan.push_back({episode_file(it, s, e), s, episode_seed(c.seed, "collect", it, s, e)});
      }
    }
    return plan;
  }

  TrainSummary train_step(const std::vector<fs::path>& data, const TrainSpec& spec,
                          const fs::path& out_dir, const std::string& label) {
    const fs::path model = out_dir / "model.alv", summary = out_dir / "train.json";
    if (fs::exists(model) && fs::exists(summary)) {
      std::fprintf(stderr, "%s: training already done\n", label.c_str());
      return read_train_summary(summary);
    }
    return train_on_datasets(data, spec, model, summary, label);
  }

  EvalSummary eval_step(const fs::path& model, const EvalSet& set, const fs::path& out,
                        const std::string& label) {
    if (fs::exists(out)) {
      std::fprintf(stderr, "%s: evaluation already done\n", label.c_str());
      return read_eval_summary(out);
    }
    return evaluate_model(model.string(), set, out, label);
  }

  TrainSpec spec(const std::string& arch, int epochs, double lr, bool pixel_norm) const {
    TrainSpec s;
    s.architecture = arch;
    s.pixel_normalisation = pixel_norm;
    s.epochs = epochs;
    s.batch = c.batch;
    s.learning_rate = lr;
    s.seed = c.seed;
    s.validation_fraction = c.validation_fraction;
    s.balance = c.balance;
    s.mirror = c.mirror;
    return s;
  }
};

IterationMetrics read_iteration(const fs::path& idir) {
  const json j = read_json(idir / "metrics.json");
  IterationMetrics m;
  try {
    m.iteration = j.at("iteration").get<int>();
    m.beta = j.at("beta").get<double>();
    m.new_labels = j.at("new_labels").get<std::size_t>();
    m.total_labels = j.at("total_labels").get<std::size_t>();
    m.disagreement = j.at("disagreement").get<double>();
    m.stop_reason = j.at("stop_reason").get<std::string>();
  } catch (const json::exception& e) {
    throw Error((idir / "metrics.json").string(),
                std::string("not iteration metrics: ") + e.what());
  }
  m.train = read_train_summary(idir / "train.json");
  m.validation = read_eval_summary(idir / "validation.json");
  m.heldout = read_eval_summary(idir / "heldout.json");
  return m;
}

bool better(const EvalSummary& a, const EvalSummary& b) {
  const double ia = a.total.interventions_per_km(), ib = b.total.interventions_per_km();
  if (ia != ib) return ia < ib;
  return a.total.mean_abs_offset_m() <= b.total.mean_abs_offset_m();
}

}  // namespace

void prepare_run_dir(const DaggerConfig& config, const fs::path& run_dir) {
  if (fs::exists(run_dir / "config.toml")) {
    throw Error(run_dir.string(),
                run_is_finished(run_dir)
                    ? "holds a finished run; choose another --out (or --resume it to reprint)"
                    : "holds an unfinished run; continue it with --resume " + run_dir.string());
  }
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) throw Error(run_dir.string(), "cannot create the run folder: " + ec.message());
  write_text_atomically(run_dir / "config.toml", dagger_config_to_toml(config));
}

bool run_is_finished(const fs::path& run_dir) { return fs::exists(run_dir / "summary.json"); }

DaggerSummary run_dagger(const DaggerConfig& c, const fs::path& run_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  if (run_is_finished(run_dir)) return read_dagger_summary(run_dir);
  // Temporaries of writers a kill interrupted (their PIDs are gone) never count: drop them.
  std::vector<fs::path> dirs = {run_dir};
  for (const auto& e : fs::recursive_directory_iterator(run_dir)) {
    if (e.is_directory()) dirs.push_back(e.path());
  }
  for (const auto& d : dirs) datasets::remove_stale_temporaries(d);
  Run run(c, run_dir);
  DaggerSummary sum;
  const std::size_t n_train = run.train.size();

  // The DAgger loop.
  std::vector<fs::path> aggregate;
  for (int i = 0; i < c.iterations; ++i) {
    const fs::path idir = run_dir / iter_name(i);
    const std::string tag = "iteration " + std::to_string(i);
    aggregate.push_back(idir / "data");
    if (fs::exists(idir / "metrics.json")) {
      sum.iterations.push_back(read_iteration(idir));
      std::fprintf(stderr, "%s: already complete\n", tag.c_str());
      if (!sum.iterations.back().stop_reason.empty()) break;
      continue;
    }
    fs::create_directories(idir);
    const double beta = beta_at(c.beta, i);
    const std::string learner = i == 0 ? "" : (run_dir / iter_name(i - 1) / "model.alv").string();
    std::fprintf(stderr, "=== %s: beta %.3f, %zu episodes on %zu scenario(s)%s ===\n", tag.c_str(),
                 beta, c.episodes_per_iteration * n_train, n_train,
                 i == 0 ? " (the expert drives)" : "");
    run.record(idir / "data", run.plan_iteration(i, 0, c.episodes_per_iteration), tag, learner,
               beta, i, false);

    IterationMetrics m;
    m.iteration = i;
    m.beta = beta;
    m.new_labels = count_labels(idir / "data", false);
    m.total_labels = m.new_labels + (i > 0 ? sum.iterations.back().total_labels : 0);
    m.disagreement = i > 0 && beta < 1 ? disagreement_of(idir / "data") : 0.0;

    TrainSpec spec = run.spec(c.learner, c.epochs, c.learning_rate, c.pixel_normalisation);
    if (i > 0 && c.warm_start) spec.warm_start = learner;
    m.train = run.train_step(aggregate, spec, idir, tag);
    m.validation = run.eval_step(idir / "model.alv", run.validation_set, idir / "validation.json",
                                 tag + " validation");
    m.heldout = run.eval_step(idir / "model.alv", run.heldout_set, idir / "heldout.json",
                              tag + " held-out");
    if (i > 0 && c.stop_disagreement > 0 && m.disagreement < c.stop_disagreement) {
      m.stop_reason =
          "the new data no longer differs (disagreement " + std::to_string(m.disagreement) + ")";
    } else if (i > 0 && c.warm_start && c.stop_param_change > 0 &&
               m.train.param_change < c.stop_param_change) {
      m.stop_reason =
          "the parameters stopped changing (" + std::to_string(m.train.param_change) + ")";
    } else if (i + 1 == c.iterations) {
      m.stop_reason = "maximum iterations";
    }
    const json j = {{"iteration", m.iteration},
                    {"beta", m.beta},
                    {"new_labels", m.new_labels},
                    {"total_labels", m.total_labels},
                    {"disagreement", m.disagreement},
                    {"param_change", m.train.param_change},
                    {"validation", eval_brief(m.validation)},
                    {"heldout", eval_brief(m.heldout)},
                    {"stop_reason", m.stop_reason}};
    write_text_atomically(idir / "metrics.json", j.dump(2) + "\n");
    std::fprintf(stderr,
                 "=== %s done: %zu labels; validation %.2f int/km, autonomy %.2f%%; held-out %.2f "
                 "int/km, autonomy %.2f%%%s%s ===\n",
                 tag.c_str(), m.total_labels, m.validation.total.interventions_per_km(),
                 m.validation.total.autonomy_pct(), m.heldout.total.interventions_per_km(),
                 m.heldout.total.autonomy_pct(),
                 m.stop_reason.empty() ? "" : "; stop: ", m.stop_reason.c_str());
    sum.iterations.push_back(std::move(m));
    if (!sum.iterations.back().stop_reason.empty()) break;
  }
  const int k = static_cast<int>(sum.iterations.size());
  for (int i = 1; i < k; ++i) {
    if (better(sum.iterations[i].validation, sum.iterations[sum.best_iteration].validation)) {
      sum.best_iteration = i;
    }
  }
  const IterationMetrics& best = sum.iterations[static_cast<std::size_t>(sum.best_iteration)];
  const std::size_t budget = sum.iterations.back().total_labels;

  // Baselines on the same expert-label budget: the expert drives the episodes DAgger's
  // iterations 1..k-1 started from (iteration 0 is shared).
  if (c.baseline_bc) {
    const fs::path bdir = run_dir / "bc";
    std::vector<PlannedEpisode> plan;
    for (int i = 1; i < k; ++i) {
      for (auto& p : run.plan_iteration(i, 0, c.episodes_per_iteration)) plan.push_back(p);
    }
    std::vector<fs::path> data = {run_dir / iter_name(0) / "data"};
    if (!plan.empty()) {
      std::fprintf(stderr, "=== baseline BC: %zu more expert episodes ===\n", plan.size());
      run.record(bdir / "data", plan, "BC", "", 1.0, 0, false);
      data.push_back(bdir / "data");
    }
    fs::create_directories(bdir);
    run.train_step(data, run.spec(c.learner, c.epochs, c.learning_rate, c.pixel_normalisation),
                   bdir, "BC");
    PolicyResult r{"BC", "bc/model.alv", 0, {}, {}};
    for (const auto& d : data) r.labels += count_labels(d, false);
    r.validation = run.eval_step(bdir / "model.alv", run.validation_set, bdir / "validation.json",
                                 "BC validation");
    r.heldout =
        run.eval_step(bdir / "model.alv", run.heldout_set, bdir / "heldout.json", "BC held-out");
    sum.policies.push_back(std::move(r));
  }
  if (c.baseline_bc_recovery) {
    // Each recorded step with views carries 1 + views/every labels on average.
    const double per_step =
        1.0 + static_cast<double>(c.recovery.shift_m.size()) / c.recovery.every_steps;
    const int per_scenario =
        std::max(1, static_cast<int>(std::lround(k * c.episodes_per_iteration / per_step)));
    std::vector<PlannedEpisode> plan;
    for (int s = 0; s < static_cast<int>(n_train); ++s) {
      for (int n = 0; n < per_scenario; ++n) {
        const int it = n / c.episodes_per_iteration, e = n % c.episodes_per_iteration;
        plan.push_back({episode_file(it, s, e), s, episode_seed(c.seed, "collect", it, s, e)});
      }
    }
    const fs::path rdir = run_dir / "bc_recovery";
    std::fprintf(stderr, "=== baseline BC + recovery views: %zu expert episodes ===\n",
                 plan.size());
    run.record(rdir / "data", plan, "BC+recovery", "", 1.0, 0, true);
    TrainSpec spec = run.spec(c.learner, c.epochs, c.learning_rate, c.pixel_normalisation);
    spec.include_recovery = true;
    run.train_step({rdir / "data"}, spec, rdir, "BC+recovery");
    PolicyResult r{
        "BC + recovery", "bc_recovery/model.alv", count_labels(rdir / "data", true), {}, {}};
    r.validation = run.eval_step(rdir / "model.alv", run.validation_set, rdir / "validation.json",
                                 "BC+recovery validation");
    r.heldout = run.eval_step(rdir / "model.alv", run.heldout_set, rdir / "heldout.json",
                              "BC+recovery held-out");
    sum.policies.push_back(std::move(r));
  }
  sum.policies.push_back({"DAgger " + c.learner, iter_name(sum.best_iteration) + "/model.alv",
                          budget, best.validation, best.heldout});
  if (!c.mlp.empty()) {
    const fs::path mdir = run_dir / "mlp";
    fs::create_directories(mdir);
    std::fprintf(stderr, "=== ALVINN MLP (%s) on the DAgger aggregate ===\n", c.mlp.c_str());
    run.train_step(aggregate,
                   run.spec(c.mlp, c.mlp_epochs, c.mlp_learning_rate, c.mlp_pixel_normalisation),
                   mdir, "MLP");
    PolicyResult r{"DAgger " + c.mlp, "mlp/model.alv", budget, {}, {}};
    r.validation = run.eval_step(mdir / "model.alv", run.validation_set, mdir / "validation.json",
                                 "MLP validation");
    r.heldout =
        run.eval_step(mdir / "model.alv", run.heldout_set, mdir / "heldout.json", "MLP held-out");
    sum.policies.push_back(std::move(r));
  }
  fs::copy_file(run_dir / iter_name(sum.best_iteration) / "model.alv", run_dir / "best.alv.tmp",
                fs::copy_options::overwrite_existing);
  fs::rename(run_dir / "best.alv.tmp", run_dir / "best.alv");

  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json pol = json::array();
  for (const auto& p : sum.policies) {
    pol.push_back({{"name", p.name},
                   {"model", p.model},
                   {"labels", p.labels},
                   {"validation", eval_brief(p.validation)},
                   {"heldout", eval_brief(p.heldout)}});
  }
  const json j = {{"iterations", k},
                  {"best_iteration", sum.best_iteration},
                  {"seconds_last_invocation", sum.seconds},
                  {"policies", pol}};
  write_text_atomically(run_dir / "summary.json", j.dump(2) + "\n");
  return sum;
}

DaggerSummary read_dagger_summary(const fs::path& run_dir) {
  const json j = read_json(run_dir / "summary.json");
  DaggerSummary s;
  try {
    const int k = j.at("iterations").get<int>();
    s.best_iteration = j.at("best_iteration").get<int>();
    s.seconds = j.at("seconds_last_invocation").get<double>();
    for (int i = 0; i < k; ++i) s.iterations.push_back(read_iteration(run_dir / iter_name(i)));
    for (const auto& p : j.at("policies")) {
      PolicyResult r;
      r.name = p.at("name").get<std::string>();
      r.model = p.at("model").get<std::string>();
      r.labels = p.at("labels").get<std::size_t>();
      const fs::path d = fs::path(r.model).parent_path();
      r.validation = read_eval_summary(run_dir / d / "validation.json");
      r.heldout = read_eval_summary(run_dir / d / "heldout.json");
      s.policies.push_back(std::move(r));
    }
  } catch (const json::exception& e) {
    throw Error((run_dir / "summary.json").string(), std::string("not a run summary: ") + e.what());
  }
  return s;
}

}  // namespace alvinn::drive
