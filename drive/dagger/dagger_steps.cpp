#include "drive/dagger/dagger_steps.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "common/ranks.h"
#include "drive/episodes/rollout.h"
#include "drive/dagger/training_input.h"
#include "drive/episodes/stats.h"
#include "drive/episodes/ranked_workers.h"
#include "drive/episodes/workers.h"
#include "nets/arch.h"
#include "nets/input_normalisation.h"
#include "nets/model_file.h"
#include "nets/trainer.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace alvinn::drive {
namespace {

nets::Model initial_model(const TrainSpec& spec, const nets::SampleShape& shape) {
  if (!spec.warm_start.empty()) return nets::load_model(spec.warm_start);
  const nets::BinLayout& bins = spec.bins;
  std::string arch = spec.architecture;
  if (nets::is_builtin_architecture(arch)) {
    std::vector<std::string> opts;
    if (arch.find("N=") == std::string::npos) opts.push_back("N=" + std::to_string(bins.count));
    if (shape.c != 1 && arch.find("C=") == std::string::npos) {
      opts.push_back("C=" + std::to_string(shape.c));
    }
    for (const auto& o : opts) {
      arch.append(arch.find(':') == std::string::npos ? ":" : ",");
      arch.append(o);
    }
  }
  nets::InputSpec in;
  in.channels = shape.c;
  in.height = shape.h;
  in.width = shape.w;
  return nets::make_model(arch, nets::HeadKind::kBins, bins, in, spec.seed,
                          "architecture '" + spec.architecture + "'");
}

}  // namespace

TrainSummary train_on_datasets(const std::vector<fs::path>& data, const TrainSpec& spec,
                               const fs::path& model_out, const std::string& label) {
  const auto t0 = std::chrono::steady_clock::now();
  datasets::TrainingOptions to;
  to.validation_fraction = spec.validation_fraction;
  to.split_seed = spec.seed;
  to.include_recovery = spec.include_recovery;
  to.mirror = spec.mirror;
  to.mirror_turns = spec.mirror_turns;
  to.balance = spec.balance ? datasets::Balance::kInverseBinFrequency : datasets::Balance::kNone;
  to.balance_commands = spec.balance_commands;
  DatasetTrainingInput in = load_dataset_training_input(data, to);
  nets::Model model = initial_model(spec, in.train->frame_shape());
  if (spec.warm_start.empty() && spec.pixel_normalisation) {
    nets::fit_pixel_normalisation(*in.train, model.input);
  }
  const std::vector<float> before(model.net.params().begin(), model.net.params().end());

  nets::TrainConfig cfg;
  cfg.epochs = spec.epochs;
  cfg.batch = spec.batch;
  cfg.seed = spec.seed;
  // Fixed shards per thread: bit-for-bit deterministic for one thread count, so a resumed
  // run retrains to the same weights.
  cfg.threads = spec.threads;
  if (spec.over_ranks) cfg.ranks = process_ranks();
  cfg.optimizer.kind = nets::OptimizerKind::kAdam;
  cfg.optimizer.learning_rate = static_cast<float>(spec.learning_rate);
  cfg.optimizer.schedule = nets::LrSchedule::kCosine;
  cfg.optimizer.total_epochs = spec.epochs;
  cfg.validation_fraction = spec.validation_fraction;
  std::fprintf(stderr, "%s: training %s on %s\n", label.c_str(),
               spec.warm_start.empty()
                   ? spec.architecture.c_str()
                   : ("warm start " + fs::path(spec.warm_start).filename().string()).c_str(),
               in.description.c_str());
  const nets::TrainingSet* val = in.validation->size() > 0 ? in.validation.get() : nullptr;
  const nets::TrainResult r =
      nets::train(model, *in.train, val, cfg, [&](const nets::EpochReport& e) {
        std::fprintf(stderr,
                     "%s:   epoch %2d/%d  train loss %.4f  val loss %.4f  within 1 bin %5.1f%%  "
                     "%6.0f samples/s%s\n",
                     label.c_str(), e.epoch, spec.epochs, e.train_loss, e.validation.loss,
                     100.0 * e.validation.within_one_bin, e.samples_per_s, e.best ? "  *" : "");
      });

  TrainSummary s;
  s.train_samples = in.train->size();
  s.validation_samples = in.validation->size();
  s.episodes = in.episodes;
  s.best_epoch = r.best_epoch;
  s.val_loss = r.best.loss;
  s.val_within_one_bin = r.best.within_one_bin;
  s.val_mean_abs_error_per_m = r.best.mean_abs_error_per_m;
  if (!spec.warm_start.empty()) {
    double d2 = 0, n2 = 0;
    const auto after = model.net.params();
    for (std::size_t i = 0; i < before.size(); ++i) {
      d2 += double(after[i] - before[i]) * double(after[i] - before[i]);
      n2 += double(before[i]) * double(before[i]);
    }
    s.param_change = n2 > 0 ? std::sqrt(d2 / n2) : 0.0;
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nets::save_model(model, model_out);
  return s;
}

EvalSummary summarise_evaluation(const EvalSet& set, const std::vector<EpisodeOutcome>& outcomes,
                                 const std::string& policy, const std::string& label) {
  EvalSummary sum;
  sum.policy = policy;
  for (std::size_t s = 0; s < set.scenarios.size(); ++s) {
    sum.scenarios.push_back({set.scenarios[s].name, s < set.set_of.size() ? set.set_of[s] : "",
                             {}, {}, {}});
  }
  for (const auto& o : outcomes) {
    if (!o.ok) {
      throw Error(label, "evaluation episode " + std::to_string(o.index) +
                             " failed twice: " + (o.failures.empty() ? "" : o.failures.back()));
    }
    const auto s = static_cast<std::size_t>(o.index / std::max(1, set.episodes));
    if (o.index < 0 || s >= sum.scenarios.size()) {
      throw Error(label, "evaluation episode " + std::to_string(o.index) + " is not one of " +
                             std::to_string(sum.scenarios.size() * set.episodes));
    }
    ScenarioEval& se = sum.scenarios[s];
    se.seeds.push_back(o.seed);
    se.episodes.push_back(o.result.metrics);
    accumulate(se.total, o.result.metrics);
    accumulate(sum.total, o.result.metrics);
    if (o.index == 0) {
      for (const auto& p : o.result.trajectory) {
        sum.first_time_s.push_back(p.time_s);
        sum.first_offset_m.push_back(p.lateral_offset_m);
      }
    }
  }
  return sum;
}

std::vector<SetEval> per_set(const EvalSummary& e) {
  std::vector<SetEval> out;
  for (const auto& se : e.scenarios) {
    auto it = std::find_if(out.begin(), out.end(), [&](const SetEval& s) { return s.name == se.set; });
    if (it == out.end()) it = out.insert(out.end(), SetEval{se.set, {}, {}});
    it->scenarios.push_back(se.scenario);
    accumulate(it->total, se.total);
  }
  return out;
}

EvalSummary evaluate_model(const std::string& model_file, const EvalSet& set,
                           const std::string& label) {
  struct Item {
    int scenario, episode;
  };
  std::vector<Item> items;
  std::vector<std::uint64_t> seeds;
  for (int s = 0; s < static_cast<int>(set.scenarios.size()); ++s) {
    for (int e = 0; e < set.episodes; ++e) {
      items.push_back({s, e});
      seeds.push_back(episode_seed(set.run_seed, set.purpose, 0, s, e));
    }
  }
  const EpisodeFn fn = [&](int index, std::uint64_t seed, int /*attempt*/) {
    RolloutJob job;
    job.episode.scenario = &set.scenarios[static_cast<std::size_t>(items[index].scenario)];
    job.episode.driver = {model_file, 0.0};
    job.episode.length_m = set.length_m;
    job.episode.traffic = set.traffic;
    job.episode.keep_trajectory = index == 0;
    return run_rollout(std::move(job), seed);
  };
  const ProgressFn progress = [&](const EpisodeOutcome& o, int done, int total) {
    const Item& it = items[static_cast<std::size_t>(o.index)];
    if (!o.ok) {
      std::fprintf(stderr, "%s: eval %d/%d FAILED: %s\n", label.c_str(), done, total,
                   o.failures.empty() ? "" : o.failures.back().c_str());
      return;
    }
    const auto& m = o.result.metrics;
    std::fprintf(stderr, "%s: eval %d/%d %s #%d: %.2f km, %d interventions, autonomy %.1f%%\n",
                 label.c_str(), done, total,
                 set.scenarios[static_cast<std::size_t>(it.scenario)].name.c_str(), it.episode,
                 m.km(), m.interventions, m.autonomy_pct());
  };
  std::vector<EpisodeHint> hints;  // for the ranks' queue: longest expected first
  for (const Item& it : items) {
    EpisodeSpec spec;
    spec.scenario = &set.scenarios[static_cast<std::size_t>(it.scenario)];
    spec.length_m = set.length_m;
    spec.traffic = set.traffic;
    hints.push_back(hint_of(spec));
  }
  const auto outcomes = run_across_ranks(seeds, set.workers, fn, progress, {}, hints);
  const EvalSummary sum = summarise_evaluation(
      set, outcomes, model_file.empty() ? "expert" : fs::path(model_file).filename().string(),
      label);
  // One line per held-out set (never pooled); validation has one set without a name.
  for (const SetEval& se : per_set(sum)) {
    const std::string name = se.name.empty() ? label : label + " [" + se.name + "]";
    std::fprintf(stderr, "%s: %.2f km, %d interventions, %.2f per km, autonomy %.2f%%%s\n",
                 name.c_str(), se.total.km(), se.total.interventions,
                 se.total.interventions_per_km(), se.total.autonomy_pct(),
                 se.total.junction_turns
                     ? (", turn success " + std::to_string(se.total.junction_turns -
                                                           se.total.missed_junction_turns) +
                        "/" + std::to_string(se.total.junction_turns))
                           .c_str()
                     : "");
    if (se.total.interventions > 0) {
      std::fprintf(stderr, "%s: interventions by place: %s\n", name.c_str(),
                   intervention_places_text(se.total).c_str());
    }
  }
  return sum;
}

}  // namespace alvinn::drive
