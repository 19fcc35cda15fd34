#include "drive/dagger/dagger.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "common/text_file.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "drive/episodes/rollout.h"
#include "nets/bins.h"

namespace fs = std::filesystem;

namespace alvinn::drive {
namespace {

std::string episode_file(int iteration, int scenario, int episode) {
  char b[48];
  std::snprintf(b, sizeof b, "it%02d_s%02d_e%03d.h5", iteration, scenario, episode);
  return b;
}

// Frames (and recovery views) counted in a dataset folder.
std::size_t count_labels(const fs::path& dir, bool with_recovery) {
  std::size_t n = 0;
  for (const auto& e : datasets::read_manifest(dir).episodes) {
    n += e.steps;
    if (with_recovery) n += datasets::read_counted_episode(dir, e).recovery.count();
  }
  return n;
}

// Share of the learner-driven frames of a folder where the learner was off by > 1 bin.
double disagreement_of(const fs::path& dir) {
  std::size_t learner = 0, off = 0;
  for (const auto& me : datasets::read_manifest(dir).episodes) {
    const datasets::Episode e = datasets::read_counted_episode(dir, me);
    for (std::size_t i = 0; i < e.steps(); ++i) {
      if (e.driver_is_expert[i]) continue;
      ++learner;
      // In the bins the labels were recorded with (the learner's).
      if (e.bins.more_than_a_bin_apart(e.driver_curvature_per_m[i], e.expert_curvature_per_m[i]))
        ++off;
    }
  }
  return learner ? static_cast<double>(off) / learner : 0.0;
}

// True when `a` is better on validation than `b`: fewer interventions per km, then a smaller
// mean |offset|.
bool better(const EvalSummary& a, const EvalSummary& b) {
  const double ia = a.total.interventions_per_km(), ib = b.total.interventions_per_km();
  if (ia != ib) return ia < ib;
  return a.total.mean_abs_offset_m() <= b.total.mean_abs_offset_m();
}

// A trained policy and its two evaluations.
struct Trained {
  TrainSummary train;
  EvalSummary validation, heldout;
};

// The steps of one run: recording, training and evaluating, each skipped when its output is
// already in the run folder.
class Experiment {
 public:
  Experiment(const DaggerConfig& config, const RunFolder& run) : c_(config), run_(run) {
    fs::create_directories(run.scenarios());
    for (const auto& n : c_.train_scenarios)
      train_.push_back(prepare_scenario(n, run.scenarios().string()));
    for (const auto& set : heldout_sets_of(c_)) {
      for (const auto& n : set.scenarios) {
        heldout_.push_back(prepare_scenario(n, run.scenarios().string()));
        heldout_set_.set_of.push_back(set.name);
      }
    }
    validation_set_.scenarios = train_;
    // Without held-out scenarios, the held-out set is the training scenarios on fresh seeds.
    heldout_set_.scenarios = heldout_.empty() ? train_ : heldout_;
    for (EvalSet* s : {&validation_set_, &heldout_set_}) {
      s->episodes = c_.eval_episodes;
      s->length_m = c_.eval_length_m;
      s->traffic = c_.traffic_vehicles;
      s->run_seed = c_.seed;
      s->workers = c_.workers;
    }
    validation_set_.purpose = "validation";
    heldout_set_.purpose = "heldout";
  }

  // DAgger iteration i: the beta_i mixture of the expert and the last learner drives, the
  // expert labels every frame, the learner retrains on the aggregate and is evaluated.
  IterationMetrics iteration(int i, const std::vector<fs::path>& aggregate,
                             std::size_t labels_before) {
    const PolicyFiles files = run_.iteration(i);
    const std::string tag = "iteration " + std::to_string(i);
    fs::create_directories(files.dir);
    const double beta = beta_at(c_.beta, i);
    const std::string learner = i == 0 ? "" : run_.iteration(i - 1).model().string();
    std::fprintf(stderr, "=== %s: beta %.3f, %zu episodes on %zu scenario(s)%s ===\n", tag.c_str(),
                 beta, c_.episodes_per_iteration * train_.size(), train_.size(),
                 i == 0 ? " (the expert drives)" : "");
    record(run_.data(i), plan(i, c_.episodes_per_iteration), tag, learner, beta, i, false);

    IterationMetrics m;
    m.iteration = i;
    m.beta = beta;
    m.new_labels = count_labels(run_.data(i), false);
    m.total_labels = m.new_labels + labels_before;
    m.disagreement = i > 0 && beta < 1 ? disagreement_of(run_.data(i)) : 0.0;
    TrainSpec spec = learner_spec();
    if (i > 0 && c_.warm_start) spec.warm_start = learner;
    const Trained t = train_and_evaluate(aggregate, spec, files, tag);
    m.train = t.train;
    m.validation = t.validation;
    m.heldout = t.heldout;
    if (i > 0 && c_.stop_disagreement > 0 && m.disagreement < c_.stop_disagreement) {
      m.stop_reason =
          "the new data no longer differs (disagreement " + std::to_string(m.disagreement) + ")";
    } else if (i > 0 && c_.warm_start && c_.stop_param_change > 0 &&
               m.train.param_change < c_.stop_param_change) {
      m.stop_reason =
          "the parameters stopped changing (" + std::to_string(m.train.param_change) + ")";
    } else if (i + 1 == c_.iterations) {
      m.stop_reason = "maximum iterations";
    }
    run_.write_iteration(m);
    std::string heldout;  // one part per held-out set, never pooled
    for (const SetEval& s : per_set(m.heldout)) {
      char b[160];
      std::snprintf(b, sizeof b, "; held-out%s%s %.2f int/km, autonomy %.2f%%",
                    s.name.empty() ? "" : " ", s.name.c_str(), s.total.interventions_per_km(),
                    s.total.autonomy_pct());
      heldout += b;
    }
    std::fprintf(stderr,
                 "=== %s done: %zu labels; validation %.2f int/km, autonomy %.2f%%%s%s%s ===\n",
                 tag.c_str(), m.total_labels, m.validation.total.interventions_per_km(),
                 m.validation.total.autonomy_pct(), heldout.c_str(),
                 m.stop_reason.empty() ? "" : "; stop: ", m.stop_reason.c_str());
    return m;
  }

  // Behaviour cloning on as many expert labels as `iterations` DAgger iterations: the expert
  // drives the episodes DAgger's iterations 1..k-1 started from (iteration 0 is shared).
  PolicyResult bc(int iterations) {
    const PolicyFiles files = run_.baseline("bc");
    std::vector<PlannedEpisode> more;
    for (int i = 1; i < iterations; ++i) {
      for (auto& p : plan(i, c_.episodes_per_iteration)) more.push_back(p);
    }
    std::vector<fs::path> data = {run_.data(0)};
    if (!more.empty()) {
      std::fprintf(stderr, "=== baseline BC: %zu more expert episodes ===\n", more.size());
      record(files.dir / "data", more, "BC", "", 1.0, 0, false);
      data.push_back(files.dir / "data");
    }
    fs::create_directories(files.dir);
    PolicyResult r{"BC", "bc/model.alv", 0, {}, {}};
    const Trained t = train_and_evaluate(data, learner_spec(), files, "BC");
    for (const auto& d : data) r.labels += count_labels(d, false);
    r.validation = t.validation;
    r.heldout = t.heldout;
    return r;
  }

  // Behaviour cloning with recovery views on about the same label budget: each recorded step
  // with views carries 1 + views/every labels on average.
  PolicyResult bc_recovery(int iterations) {
    const double per_step =
        1.0 + static_cast<double>(c_.recovery.shift_m.size()) / c_.recovery.every_steps;
    const int per_scenario = std::max(
        1, static_cast<int>(std::lround(iterations * c_.episodes_per_iteration / per_step)));
    std::vector<PlannedEpisode> episodes;
    for (int s = 0; s < static_cast<int>(train_.size()); ++s) {
      for (int n = 0; n < per_scenario; ++n) {
        const int it = n / c_.episodes_per_iteration, e = n % c_.episodes_per_iteration;
        episodes.push_back({episode_file(it, s, e), s, episode_seed(c_.seed, "collect", it, s, e)});
      }
    }
    const PolicyFiles files = run_.baseline("bc_recovery");
    std::fprintf(stderr, "=== baseline BC + recovery views: %zu expert episodes ===\n",
                 episodes.size());
    record(files.dir / "data", episodes, "BC+recovery", "", 1.0, 0, true);
    TrainSpec spec = learner_spec();
    spec.include_recovery = true;
    const Trained t = train_and_evaluate({files.dir / "data"}, spec, files, "BC+recovery");
    return {"BC + recovery", "bc_recovery/model.alv", count_labels(files.dir / "data", true),
            t.validation, t.heldout};
  }

  // ALVINN's MLP trained on DAgger's final aggregate (`labels` of them), then on its own
  // DAgger rounds' data too (mlp_dagger_iterations).
  PolicyResult mlp(const std::vector<fs::path>& aggregate, std::size_t labels) {
    const PolicyFiles files = run_.baseline("mlp");
    fs::create_directories(files.dir);
    std::fprintf(stderr, "=== ALVINN MLP (%s) on the DAgger aggregate ===\n", c_.mlp.c_str());
    const TrainSpec s =
        spec(c_.mlp, c_.mlp_epochs, c_.mlp_learning_rate, c_.mlp_pixel_normalisation);
    // The MLP's own DAgger rounds: round j's model (trained on the aggregate and the data of
    // rounds < j) drives, the expert labels, and the next model adds that data.
    std::vector<fs::path> data = aggregate;
    for (int j = 0; j < c_.mlp_dagger_iterations; ++j) {
      char name[32];
      std::snprintf(name, sizeof name, "round_%02d", j);
      const PolicyFiles round{files.dir / name};
      const std::string tag = std::string("MLP ") + name;
      fs::create_directories(round.dir);
      if (!fs::exists(round.model())) train_on_datasets(data, s, round.model(), tag);
      // Iteration numbers past DAgger's own: seeds and episode files of their own.
      const int it = c_.iterations + j;
      std::fprintf(stderr, "=== %s: the MLP drives (beta 0), the expert labels ===\n",
                   tag.c_str());
      record(round.dir / "data", plan(it, c_.episodes_per_iteration), tag,
             round.model().string(), 0.0, it, false);
      labels += count_labels(round.dir / "data", false);
      data.push_back(round.dir / "data");
    }
    const Trained t = train_and_evaluate(data, s, files, "MLP");
    return {"DAgger " + c_.mlp, "mlp/model.alv", labels, t.validation, t.heldout};
  }

 private:
  // Records `episodes` into `data` (skipping what is there): the expert alone (model ""),
  // or the mixture of the expert and `model` with `beta`.
  void record(const fs::path& data, const std::vector<PlannedEpisode>& episodes,
              const std::string& label, const std::string& model, double beta, int iteration,
              bool recovery) {
    record_episodes(data, episodes, c_.workers, label, [&](const PlannedEpisode& p) {
      RolloutJob job;
      job.episode.scenario = &train_[static_cast<std::size_t>(p.scenario)];
      job.episode.driver = {model, beta};
      job.episode.length_m = c_.episode_length_m;
      job.episode.traffic = c_.traffic_vehicles;
      job.episode.dagger_iteration = iteration;
      job.episode.recovery = recovery ? &c_.recovery : nullptr;
      job.episode.label_bins = *bin_layout_named(c_.bins);
      job.dataset_dir = data;
      job.file_name = p.file;
      return job;
    });
  }

  // The first `episodes` episodes of iteration `it` on every training scenario.
  std::vector<PlannedEpisode> plan(int it, int episodes) const {
    std::vector<PlannedEpisode> out;
    for (int s = 0; s < static_cast<int>(train_.size()); ++s) {
      for (int e = 0; e < episodes; ++e) {
        out.push_back({episode_file(it, s, e), s, episode_seed(c_.seed, "collect", it, s, e)});
      }
    }
    return out;
  }

  // Trains on `data` into files.model() and evaluates with beta = 0 on both sets; each of
  // the three parts is skipped when its file exists.
  Trained train_and_evaluate(const std::vector<fs::path>& data, const TrainSpec& spec,
                             const PolicyFiles& files, const std::string& label) {
    Trained t;
    if (fs::exists(files.model()) && fs::exists(files.train())) {
      std::fprintf(stderr, "%s: training already done\n", label.c_str());
      t.train = read_train_summary(files.train());
    } else {
      t.train = train_on_datasets(data, spec, files.model(), label);
      write_train_summary(files.train(), t.train);
    }
    t.validation =
        evaluate(files.model(), validation_set_, files.validation(), label + " validation");
    t.heldout = evaluate(files.model(), heldout_set_, files.heldout(), label + " held-out");
    return t;
  }

  EvalSummary evaluate(const fs::path& model, const EvalSet& set, const fs::path& out,
                       const std::string& label) {
    if (fs::exists(out)) {
      std::fprintf(stderr, "%s: evaluation already done\n", label.c_str());
      return read_eval_summary(out);
    }
    EvalSummary e = evaluate_model(model.string(), set, label);
    write_eval_summary(out, e);
    return e;
  }

  TrainSpec learner_spec() const {
    return spec(c_.learner, c_.epochs, c_.learning_rate, c_.pixel_normalisation);
  }

  TrainSpec spec(const std::string& arch, int epochs, double lr, bool pixel_norm) const {
    TrainSpec s;
    s.over_ranks = c_.train_over_ranks;
    s.architecture = arch;
    s.pixel_normalisation = pixel_norm;
    s.epochs = epochs;
    s.batch = c_.batch;
    s.threads = c_.train_threads;
    s.learning_rate = lr;
    s.seed = c_.seed;
    s.validation_fraction = c_.validation_fraction;
    s.balance = c_.balance;
    s.balance_commands = c_.balance_commands;
    s.mirror = c_.mirror;
    s.mirror_turns = c_.mirror_turns;
    s.bins = *bin_layout_named(c_.bins);
    return s;
  }

  const DaggerConfig& c_;
  const RunFolder& run_;
  std::vector<Scenario> train_, heldout_;  // converted
  EvalSet validation_set_, heldout_set_;
};

}  // namespace

DaggerSummary run_dagger(const DaggerConfig& c, const fs::path& run_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  const RunFolder run(run_dir);
  if (run.finished()) return run.read_summary();
  // Temporaries of writers a kill interrupted (their PIDs are gone) never count: drop them.
  run.remove_stale_temporaries();
  Experiment x(c, run);
  DaggerSummary sum;

  // The DAgger loop: iteration 0 is behaviour cloning (beta = 1).
  std::vector<fs::path> aggregate;
  for (int i = 0; i < c.iterations; ++i) {
    aggregate.push_back(run.data(i));
    if (run.has_iteration(i)) {
      sum.iterations.push_back(run.read_iteration(i));
      std::fprintf(stderr, "iteration %d: already complete\n", i);
    } else {
      const std::size_t before = i > 0 ? sum.iterations.back().total_labels : 0;
      sum.iterations.push_back(x.iteration(i, aggregate, before));
    }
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

  // The baselines on the same expert-label budget, then DAgger's best learner, then the MLP.
  if (c.baseline_bc) sum.policies.push_back(x.bc(k));
  if (c.baseline_bc_recovery) sum.policies.push_back(x.bc_recovery(k));
  sum.policies.push_back({"DAgger " + c.learner,
                          RunFolder::iteration_name(sum.best_iteration) + "/model.alv", budget,
                          best.validation, best.heldout});
  if (!c.mlp.empty()) sum.policies.push_back(x.mlp(aggregate, budget));

  copy_file_atomically(run.iteration(sum.best_iteration).model(), run.best_model());
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.write_summary(sum);
  return sum;
}

}  // namespace alvinn::drive
