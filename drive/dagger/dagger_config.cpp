#include "drive/dagger/dagger_config.h"

#include <cctype>
#include <cmath>

#include "common/config_keys.h"
#include "common/error.h"
#include "common/problems.h"
#include "common/steering_bins.h"
#include "common/text_file.h"
#include "drive/episodes/workers.h"
#include "drive/world/toml_keys.h"

namespace alvinn::drive {
namespace {

using Key = ConfigKey<DaggerConfig>;

// Accessors of the table below; one line per key.
#define ALVINN_MEMBER(type, expr) \
  static_cast<type& (*)(DaggerConfig&)>([](DaggerConfig& c) -> type& { return expr; })

bool set_beta_kind(DaggerConfig& c, const std::string& name) {
  for (BetaKind k : {BetaKind::kIndicator, BetaKind::kExponential, BetaKind::kLinear}) {
    if (name == beta_kind_name(k)) {
      c.beta.kind = k;
      return true;
    }
  }
  return false;
}

// Every key of the experiment config, declared once: read, range-checked, printed and
// written back from this table, in this order (the field comments of dagger_config.h say
// more about each).
const Key kKeys[] = {
    {"run", "seed", ALVINN_MEMBER(std::uint64_t, c.seed), Range::any(),
     "base of every episode seed, the split and the initialisation"},
    {"run", "workers", ALVINN_MEMBER(int, c.workers), kWorkerRange, "episode worker processes"},
    {"scenarios", "train", ALVINN_MEMBER(std::vector<std::string>, c.train_scenarios), Range::any(),
     "built-in names or TOML files, each optionally with :lane=N"},
    {"scenarios", "heldout", ALVINN_MEMBER(std::vector<std::string>, c.heldout_scenarios),
     Range::any(),
     "older form: one held-out set named heldout, replacing the [[heldout]] sets (when not "
     "empty; when given, even empty, without [[heldout]]: no other sets)"},
    {"episodes", "per_iteration", ALVINN_MEMBER(int, c.episodes_per_iteration),
     Range::integers(1, 1000), "recorded episodes per training scenario and iteration"},
    {"episodes", "length_m", ALVINN_MEMBER(double, c.episode_length_m), Range::closed(50, 1e5),
     "[m] of each training episode"},
    {"episodes", "eval_episodes", ALVINN_MEMBER(int, c.eval_episodes), Range::integers(1, 1000),
     "per scenario, for validation and for held-out evaluation"},
    {"episodes", "eval_length_m", ALVINN_MEMBER(double, c.eval_length_m), Range::closed(50, 1e5),
     "[m] of each evaluation episode"},
    {"episodes", "traffic", ALVINN_MEMBER(int, c.traffic_vehicles),
     Range::integers(-1, kMaxTrafficVehicles), "overrides the scenarios' traffic when >= 0"},
    {"dagger", "iterations", ALVINN_MEMBER(int, c.iterations), Range::integers(1, 100),
     "maximum number of DAgger iterations, iteration 0 included"},
    {"dagger", "beta",
     ChoiceKey<DaggerConfig>{
         [](const DaggerConfig& c) -> std::string { return beta_kind_name(c.beta.kind); },
         set_beta_kind, "indicator, exponential or linear"},
     Range::any(), "beta schedule: indicator, exponential (beta_p^i) or linear"},
    {"dagger", "beta_p", ALVINN_MEMBER(double, c.beta.p), Range::open(0, 1),
     "base of the exponential schedule"},
    {"dagger", "beta_iterations_to_zero", ALVINN_MEMBER(int, c.beta.iterations_to_zero),
     Range::integers(1), "the linear schedule reaches 0 at this iteration"},
    {"dagger", "warm_start", ALVINN_MEMBER(bool, c.warm_start), Range::any(),
     "retrain from the previous model (else from scratch)"},
    {"dagger", "stop_disagreement", ALVINN_MEMBER(double, c.stop_disagreement),
     Range::half_open(0, 1), "stop when fewer new frames than this share disagree (0 = off)"},
    {"dagger", "stop_param_change", ALVINN_MEMBER(double, c.stop_param_change),
     Range::half_open(0, 1), "stop when the parameters change less than this (0 = off)"},
    {"training", "learner", ALVINN_MEMBER(std::string, c.learner), Range::any(),
     "architecture of the DAgger learner (nets/arch.h)"},
    {"training", "bins", ALVINN_MEMBER(std::string, c.bins), Range::any(),
     "steering bins of labels and fresh models: default, junction or turns"},
    {"training", "mlp", ALVINN_MEMBER(std::string, c.mlp), Range::any(),
     "ALVINN's MLP, trained on the final aggregate (\"\" = none)"},
    {"training", "epochs", ALVINN_MEMBER(int, c.epochs), Range::integers(1, 1000),
     "training epochs (the first training; warm starts too)"},
    {"training", "mlp_epochs", ALVINN_MEMBER(int, c.mlp_epochs), Range::integers(1, 1000),
     "training epochs of the MLP"},
    {"training", "batch", ALVINN_MEMBER(int, c.batch), Range::integers(1, 4096),
     "samples per step"},
    {"training", "threads", ALVINN_MEMBER(int, c.train_threads), Range::integers(1, 64),
     "training threads (fixed: the models depend on the count, not on the machine)"},
    {"training", "learning_rate", ALVINN_MEMBER(double, c.learning_rate), Range::open(0, 1),
     "Adam's learning rate (cosine schedule)"},
    {"training", "mlp_learning_rate", ALVINN_MEMBER(double, c.mlp_learning_rate), Range::open(0, 1),
     "the MLP's learning rate"},
    {"training", "validation_fraction", ALVINN_MEMBER(double, c.validation_fraction),
     Range::half_open(0, 1), "share of episodes held out of training (by episode)"},
    {"training", "balance", ALVINN_MEMBER(bool, c.balance), Range::any(),
     "inverse bin-frequency sample weights"},
    {"training", "balance_commands", ALVINN_MEMBER(bool, c.balance_commands), Range::any(),
     "route-command sample weights (every command the same total weight)"},
    {"training", "mirror", ALVINN_MEMBER(bool, c.mirror), Range::any(),
     "add left-right mirrored copies"},
    {"training", "mirror_turns", ALVINN_MEMBER(bool, c.mirror_turns), Range::any(),
     "with mirror: mirror the junction turns' frames too (left and right commands)"},
    {"training", "pixel_normalisation", ALVINN_MEMBER(bool, c.pixel_normalisation), Range::any(),
     "per-pixel input standardisation of the learner and the baselines"},
    {"training", "mlp_pixel_normalisation", ALVINN_MEMBER(bool, c.mlp_pixel_normalisation),
     Range::any(), "per-pixel input standardisation of the MLP"},
    {"training", "mlp_dagger_iterations", ALVINN_MEMBER(int, c.mlp_dagger_iterations),
     Range::integers(0, 10),
     "DAgger rounds of the MLP itself after the aggregate (it drives, the expert labels)"},
    {"training", "over_ranks", ALVINN_MEMBER(bool, c.train_over_ranks), Range::any(),
     "under mpirun: each rank trains a fixed part of every batch (else every rank the whole); "
     "the models then depend on the number of ranks (docs/SCALING.md)"},
    {"recovery", "shift_m", ALVINN_MEMBER(std::vector<double>, c.recovery.shift_m),
     Range::closed(-3, 3), "[m] sideways shift of each recovery view, positive = left"},
    {"recovery", "yaw_deg", ALVINN_MEMBER(std::vector<double>, c.recovery.yaw_deg),
     Range::closed(-45, 45), "[deg] rotation of each recovery view, counter-clockwise"},
    {"recovery", "every_steps", ALVINN_MEMBER(int, c.recovery.every_steps), Range::integers(1),
     "render the views at every n-th recorded step"},
    {"baselines", "bc", ALVINN_MEMBER(bool, c.baseline_bc), Range::any(),
     "BC on as many expert labels as DAgger's final aggregate"},
    {"baselines", "bc_recovery", ALVINN_MEMBER(bool, c.baseline_bc_recovery), Range::any(),
     "BC with recovery views, same label budget"},
};
#undef ALVINN_MEMBER

// A set's name: shown in tables and file names' text, so short and plain.
bool plain_set_name(const std::string& n) {
  if (n.empty() || n.size() > 40) return false;
  for (unsigned char ch : n) {
    if (!std::isalnum(ch) && ch != ' ' && ch != '_' && ch != '-' && ch != '.' && ch != '+')
      return false;
  }
  return true;
}

// Reads the [[heldout]] array of tables into c.heldout_sets.
void read_heldout_sets(const toml::node& node, DaggerConfig& c, Problems& p) {
  c.heldout_sets.clear();
  const toml::array* a = node.as_array();
  if (!a || !a->is_array_of_tables()) {
    p.add("heldout: expected [[heldout]] tables, each with name = \"...\" and scenarios = [...]");
    return;
  }
  int i = 0;
  for (const auto& e : *a) {
    const toml::table& t = *e.as_table();
    const std::string where = "heldout[" + std::to_string(i++) + "]";
    for (const auto& [k, v] : t) {
      (void)v;
      if (k.str() != "name" && k.str() != "scenarios")
        p.add("unknown key '" + where + "." + std::string(k.str()) + "'");
    }
    HeldoutSet set;
    if (const auto n = t["name"].value<std::string>()) {
      set.name = *n;
    } else {
      p.add(where + ".name: expected a string");
    }
    const toml::array* list = t["scenarios"].as_array();
    bool ok = list != nullptr;
    if (list) {
      for (const auto& sn : *list) {
        if (const auto v = sn.value<std::string>()) {
          set.scenarios.push_back(*v);
        } else {
          ok = false;
        }
      }
    }
    if (!ok) p.add(where + ".scenarios: expected an array of scenario names");
    c.heldout_sets.push_back(std::move(set));
  }
}

}  // namespace

std::vector<HeldoutSet> default_heldout_sets() {
  return {{"track", {"boulevard"}},
          {"seeds",
           {"grid:101", "grid:102", "grid:103", "grid:104", "grid:105", "random:101", "random:102",
            "random:103", "random:104", "random:105"}},
          {"family", {"spider:101", "spider:102", "spider:103", "spider:104", "spider:105"}}};
}

std::vector<HeldoutSet> heldout_sets_of(const DaggerConfig& c) {
  if (!c.heldout_scenarios.empty()) return {{"heldout", c.heldout_scenarios}};
  return c.heldout_sets;
}

double beta_at(const BetaSchedule& s, int i) {
  if (i <= 0) return 1.0;
  switch (s.kind) {
    case BetaKind::kIndicator:
      return 0.0;
    case BetaKind::kExponential:
      return std::pow(s.p, i);
    case BetaKind::kLinear:
      return std::max(0.0, 1.0 - static_cast<double>(i) / s.iterations_to_zero);
  }
  return 0.0;
}

const char* beta_kind_name(BetaKind k) {
  switch (k) {
    case BetaKind::kIndicator:
      return "indicator";
    case BetaKind::kExponential:
      return "exponential";
    case BetaKind::kLinear:
      return "linear";
  }
  return "?";
}

const Range& dagger_config_key_range(std::string_view key) {
  for (const auto& k : kKeys)
    if (k.full_name() == key) return k.range;
  ALVINN_CHECK_MSG(false, "no such DAgger config key");
}

std::vector<std::string> dagger_config_problems(const DaggerConfig& c) {
  Problems p;
  check_ranges<DaggerConfig>(kKeys, c, p);
  p.need(!c.train_scenarios.empty(), "scenarios.train must name at least one scenario");
  const std::vector<HeldoutSet> sets = heldout_sets_of(c);
  std::vector<const std::string*> heldout;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const HeldoutSet& set = sets[i];
    p.need(plain_set_name(set.name),
           "heldout set '" + set.name +
               "': a name is 1 to 40 letters, digits, spaces or _ - . + characters");
    p.need(!set.scenarios.empty(), "heldout set '" + set.name + "' names no scenario");
    for (std::size_t j = 0; j < i; ++j) {
      p.need(sets[j].name != set.name, "heldout set '" + set.name + "' is given twice");
    }
    for (const auto& s : set.scenarios) heldout.push_back(&s);
  }
  for (const auto* list : {&c.train_scenarios}) {
    for (const auto& s : *list) {
      const ScenarioChoice sc = parse_scenario_choice(s);
      p.need(sc.lane != -2 && !sc.scenario.empty(),
             "scenario '" + s + "': expected NAME or NAME:lane=N with N in 0..99");
    }
  }
  for (std::size_t i = 0; i < heldout.size(); ++i) {
    const std::string& h = *heldout[i];
    const ScenarioChoice sc = parse_scenario_choice(h);
    p.need(sc.lane != -2 && !sc.scenario.empty(),
           "scenario '" + h + "': expected NAME or NAME:lane=N with N in 0..99");
    for (std::size_t j = 0; j < i; ++j) {
      p.need(*heldout[j] != h, "held-out scenario '" + h + "' is in two held-out sets (or twice)");
    }
  }
  for (const auto& s : c.train_scenarios) {
    for (const auto* h : heldout) {
      // The same track in another lane is still the same track.
      p.need(parse_scenario_choice(s).scenario != parse_scenario_choice(*h).scenario,
             "scenario '" + s + "' is both trained on and held out");
    }
  }
  p.need(!c.learner.empty(), "training.learner must name an architecture");
  p.need(bin_layout_named(c.bins).has_value(),
         "training.bins '" + c.bins + "': expected default, junction or turns");
  p.need(c.recovery.shift_m.size() == c.recovery.yaw_deg.size(),
         "recovery.shift_m and recovery.yaw_deg must have the same length (one view each)");
  p.need(!c.baseline_bc_recovery || !c.recovery.shift_m.empty(),
         "baselines.bc_recovery needs at least one recovery view");
  return p.list();
}

DaggerConfig parse_dagger_config(std::string_view text, const std::string& file) {
  toml::table root = parse_toml(text, file);
  DaggerConfig c;
  Problems p;
  // The held-out sets are an array of tables, outside the key table.
  const bool old_form = root["scenarios"]["heldout"].node() != nullptr;
  if (toml::node* sets = root.get("heldout")) {
    read_heldout_sets(*sets, c, p);
  } else if (old_form) {
    c.heldout_sets.clear();  // `[scenarios] heldout` alone: that list is all that is held out
  }
  const bool new_form = root.contains("heldout");
  root.erase("heldout");
  read_toml_keys<DaggerConfig>(root, kKeys, c, p);
  if (new_form && !c.heldout_scenarios.empty()) {
    p.add("scenarios.heldout and [[heldout]] both give held-out scenarios: use [[heldout]] "
          "sets alone (or leave scenarios.heldout empty)");
    DaggerConfig sets = c;  // the [[heldout]] sets' own problems too
    sets.heldout_scenarios.clear();
    p.add_all(dagger_config_problems(sets));
  } else {
    p.add_all(dagger_config_problems(c));
  }
  p.throw_if_any(file);
  return c;
}

DaggerConfig load_dagger_config(const std::string& path) {
  return parse_dagger_config(read_text_file(path, kMaxConfigFileBytes), path);
}

std::string dagger_config_to_toml(const DaggerConfig& c, bool with_help) {
  std::string out = write_toml<DaggerConfig>(
      kKeys, c, "# alvinn dagger experiment (see drive/dagger/dagger_config.h for every key)\n",
      with_help);
  // The sets only when they are what the experiment evaluates (the older form replaces them).
  if (c.heldout_scenarios.empty()) {
    if (with_help && !c.heldout_sets.empty()) {
      out += "\n# held-out sets, each evaluated and reported on its own (never pooled); none: "
             "the training\n# scenarios on fresh seeds\n";
    }
    for (const auto& set : c.heldout_sets) {
      out += "\n[[heldout]]\nname = " + toml_quoted(set.name) +
             "\nscenarios = " + toml_value(set.scenarios) + "\n";
    }
  }
  return out;
}

}  // namespace alvinn::drive
