#include "drive/dagger/dagger_config.h"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace alvinn::drive {
namespace {

// Reads one section of the config, collecting every problem instead of stopping.
class Reader {
 public:
  Reader(const toml::table* t, std::string section, std::vector<std::string>& problems)
      : t_(t), section_(std::move(section)), problems_(problems) {}

  void check_keys(std::initializer_list<const char*> known) {
    if (!t_) return;
    for (const auto& [k, v] : *t_) {
      bool ok = false;
      for (const char* n : known) ok = ok || k.str() == n;
      if (!ok) problems_.push_back("unknown key '" + name(std::string(k.str())) + "'");
    }
  }
  void number(const char* key, double& out) {
    const toml::node* n = node(key);
    if (!n) return;
    if (!n->is_number()) return bad(key, "expected a number");
    out = n->value<double>().value_or(out);
  }
  void integer(const char* key, int& out) {
    const toml::node* n = node(key);
    if (!n) return;
    if (!n->is_integer()) return bad(key, "expected an integer");
    out = static_cast<int>(n->value<std::int64_t>().value_or(out));
  }
  void seed(const char* key, std::uint64_t& out) {
    const toml::node* n = node(key);
    if (!n) return;
    if (!n->is_integer() || n->value<std::int64_t>().value_or(-1) < 0) {
      return bad(key, "expected a non-negative integer");
    }
    out = static_cast<std::uint64_t>(*n->value<std::int64_t>());
  }
  void boolean(const char* key, bool& out) {
    const toml::node* n = node(key);
    if (!n) return;
    if (!n->is_boolean()) return bad(key, "expected true or false");
    out = *n->value<bool>();
  }
  void string(const char* key, std::string& out) {
    const toml::node* n = node(key);
    if (!n) return;
    if (!n->is_string()) return bad(key, "expected a string");
    out = *n->value<std::string>();
  }
  void strings(const char* key, std::vector<std::string>& out) {
    const toml::node* n = node(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a) return bad(key, "expected an array of strings");
    out.clear();
    for (const auto& e : *a) {
      if (!e.is_string()) return bad(key, "expected an array of strings");
      out.push_back(*e.value<std::string>());
    }
  }
  void numbers(const char* key, std::vector<double>& out) {
    const toml::node* n = node(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a) return bad(key, "expected an array of numbers");
    out.clear();
    for (const auto& e : *a) {
      if (!e.is_number()) return bad(key, "expected an array of numbers");
      out.push_back(*e.value<double>());
    }
  }

 private:
  const toml::node* node(const char* key) const { return t_ ? t_->get(key) : nullptr; }
  std::string name(const std::string& key) const { return section_ + "." + key; }
  void bad(const char* key, const char* what) { problems_.push_back(name(key) + ": " + what); }

  const toml::table* t_;
  std::string section_;
  std::vector<std::string>& problems_;
};

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : sep) + e;
  return s;
}

void need(bool ok, const std::string& problem, std::vector<std::string>& p) {
  if (!ok) p.push_back(problem);
}

std::string toml_string(const std::string& v) {
  std::string s = "\"";
  for (char c : v) s += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return s + "\"";
}

std::string toml_strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + toml_string(v[i]);
  return s + "]";
}

std::string toml_numbers(const std::vector<double>& v) {
  std::ostringstream os;
  os.precision(17);
  os << "[";
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << "]";
  return os.str();
}

}  // namespace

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

ScenarioChoice parse_scenario_choice(const std::string& spec) {
  ScenarioChoice c;
  c.scenario = spec;
  const std::string kSuffix = ":lane=";
  const auto at = spec.rfind(kSuffix);
  if (at == std::string::npos) return c;
  c.scenario = spec.substr(0, at);
  const std::string digits = spec.substr(at + kSuffix.size());
  c.lane = -2;  // malformed until proven otherwise
  if (!digits.empty() && digits.size() <= 2 &&
      digits.find_first_not_of("0123456789") == std::string::npos) {
    c.lane = std::stoi(digits);
  }
  return c;
}

std::vector<std::string> dagger_config_problems(const DaggerConfig& c) {
  std::vector<std::string> p;
  need(c.workers >= 1 && c.workers <= 64, "run.workers must be in 1..64", p);
  need(!c.train_scenarios.empty(), "scenarios.train must name at least one scenario", p);
  for (const auto* list : {&c.train_scenarios, &c.heldout_scenarios}) {
    for (const auto& s : *list) {
      const ScenarioChoice sc = parse_scenario_choice(s);
      need(sc.lane != -2 && !sc.scenario.empty(),
           "scenario '" + s + "': expected NAME or NAME:lane=N with N in 0..99", p);
    }
  }
  for (const auto& s : c.train_scenarios) {
    for (const auto& h : c.heldout_scenarios) {
      // The same track in another lane is still the same track.
      need(parse_scenario_choice(s).scenario != parse_scenario_choice(h).scenario,
           "scenario '" + s + "' is both trained on and held out", p);
    }
  }
  need(c.episodes_per_iteration >= 1 && c.episodes_per_iteration <= 1000,
       "episodes.per_iteration must be in 1..1000", p);
  need(c.episode_length_m >= 50 && c.episode_length_m <= 1e5,
       "episodes.length_m must be in [50, 100000]", p);
  need(c.eval_episodes >= 1 && c.eval_episodes <= 1000, "episodes.eval_episodes must be in 1..1000",
       p);
  need(c.eval_length_m >= 50 && c.eval_length_m <= 1e5,
       "episodes.eval_length_m must be in [50, 100000]", p);
  need(c.traffic_vehicles >= -1 && c.traffic_vehicles <= 500, "episodes.traffic must be in -1..500",
       p);
  need(c.iterations >= 1 && c.iterations <= 100, "dagger.iterations must be in 1..100", p);
  need(c.beta.p > 0 && c.beta.p < 1, "dagger.beta_p must be in (0, 1)", p);
  need(c.beta.iterations_to_zero >= 1, "dagger.beta_iterations_to_zero must be at least 1", p);
  need(c.stop_disagreement >= 0 && c.stop_disagreement < 1,
       "dagger.stop_disagreement must be in [0, 1)", p);
  need(c.stop_param_change >= 0 && c.stop_param_change < 1,
       "dagger.stop_param_change must be in [0, 1)", p);
  need(!c.learner.empty(), "training.learner must name an architecture", p);
  need(c.epochs >= 1 && c.epochs <= 1000, "training.epochs must be in 1..1000", p);
  need(c.mlp_epochs >= 1 && c.mlp_epochs <= 1000, "training.mlp_epochs must be in 1..1000", p);
  need(c.batch >= 1 && c.batch <= 4096, "training.batch must be in 1..4096", p);
  need(c.learning_rate > 0 && c.learning_rate < 1, "training.learning_rate must be in (0, 1)", p);
  need(c.mlp_learning_rate > 0 && c.mlp_learning_rate < 1,
       "training.mlp_learning_rate must be in (0, 1)", p);
  need(c.validation_fraction >= 0 && c.validation_fraction < 1,
       "training.validation_fraction must be in [0, 1)", p);
  need(c.recovery.shift_m.size() == c.recovery.yaw_deg.size(),
       "recovery.shift_m and recovery.yaw_deg must have the same length (one view each)", p);
  for (double s : c.recovery.shift_m)
    need(std::fabs(s) <= 3.0, "recovery.shift_m values must be within ±3 m", p);
  for (double y : c.recovery.yaw_deg)
    need(std::fabs(y) <= 45.0, "recovery.yaw_deg values must be within ±45°", p);
  need(c.recovery.every_steps >= 1, "recovery.every_steps must be at least 1", p);
  need(!c.baseline_bc_recovery || !c.recovery.shift_m.empty(),
       "baselines.bc_recovery needs at least one recovery view", p);
  return p;
}

DaggerConfig parse_dagger_config(std::string_view text, const std::string& file) {
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "malformed TOML at line " << e.source().begin.line << ": " << e.description();
    throw Error(file, os.str());
  }
  DaggerConfig c;
  std::vector<std::string> p;
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    static const char* kSections[] = {"run",      "scenarios", "episodes", "dagger",
                                      "training", "recovery",  "baselines"};
    bool ok = false;
    for (const char* s : kSections) ok = ok || key == s;
    if (!ok)
      p.push_back("unknown section '" + key + "'");
    else if (!v.is_table())
      p.push_back("'" + key + "' must be a table ([" + key + "])");
  }
  auto section = [&](const char* name) {
    const toml::node* n = root.get(name);
    return n ? n->as_table() : nullptr;
  };
  Reader run(section("run"), "run", p);
  run.check_keys({"seed", "workers"});
  run.seed("seed", c.seed);
  run.integer("workers", c.workers);

  Reader sc(section("scenarios"), "scenarios", p);
  sc.check_keys({"train", "heldout"});
  sc.strings("train", c.train_scenarios);
  sc.strings("heldout", c.heldout_scenarios);

  Reader ep(section("episodes"), "episodes", p);
  ep.check_keys({"per_iteration", "length_m", "eval_episodes", "eval_length_m", "traffic"});
  ep.integer("per_iteration", c.episodes_per_iteration);
  ep.number("length_m", c.episode_length_m);
  ep.integer("eval_episodes", c.eval_episodes);
  ep.number("eval_length_m", c.eval_length_m);
  ep.integer("traffic", c.traffic_vehicles);

  Reader dg(section("dagger"), "dagger", p);
  dg.check_keys({"iterations", "beta", "beta_p", "beta_iterations_to_zero", "warm_start",
                 "stop_disagreement", "stop_param_change"});
  dg.integer("iterations", c.iterations);
  std::string beta = beta_kind_name(c.beta.kind);
  dg.string("beta", beta);
  if (beta == "indicator")
    c.beta.kind = BetaKind::kIndicator;
  else if (beta == "exponential")
    c.beta.kind = BetaKind::kExponential;
  else if (beta == "linear")
    c.beta.kind = BetaKind::kLinear;
  else
    p.push_back("dagger.beta: '" + beta + "' is not indicator, exponential or linear");
  dg.number("beta_p", c.beta.p);
  dg.integer("beta_iterations_to_zero", c.beta.iterations_to_zero);
  dg.boolean("warm_start", c.warm_start);
  dg.number("stop_disagreement", c.stop_disagreement);
  dg.number("stop_param_change", c.stop_param_change);

  Reader tr(section("training"), "training", p);
  tr.check_keys({"learner", "mlp", "epochs", "mlp_epochs", "batch", "learning_rate",
                 "mlp_learning_rate", "validation_fraction", "balance", "mirror",
                 "pixel_normalisation", "mlp_pixel_normalisation"});
  tr.string("learner", c.learner);
  tr.string("mlp", c.mlp);
  tr.integer("epochs", c.epochs);
  tr.integer("mlp_epochs", c.mlp_epochs);
  tr.integer("batch", c.batch);
  tr.number("learning_rate", c.learning_rate);
  tr.number("mlp_learning_rate", c.mlp_learning_rate);
  tr.number("validation_fraction", c.validation_fraction);
  tr.boolean("balance", c.balance);
  tr.boolean("mirror", c.mirror);
  tr.boolean("pixel_normalisation", c.pixel_normalisation);
  tr.boolean("mlp_pixel_normalisation", c.mlp_pixel_normalisation);

  Reader rc(section("recovery"), "recovery", p);
  rc.check_keys({"shift_m", "yaw_deg", "every_steps"});
  rc.numbers("shift_m", c.recovery.shift_m);
  rc.numbers("yaw_deg", c.recovery.yaw_deg);
  rc.integer("every_steps", c.recovery.every_steps);

  Reader bl(section("baselines"), "baselines", p);
  bl.check_keys({"bc", "bc_recovery"});
  bl.boolean("bc", c.baseline_bc);
  bl.boolean("bc_recovery", c.baseline_bc_recovery);

  for (auto& s : dagger_config_problems(c)) p.push_back(std::move(s));
  if (!p.empty()) throw Error(file, join(p, "; "));
  return c;
}

DaggerConfig load_dagger_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open the DAgger config");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_dagger_config(ss.str(), path);
}

std::string dagger_config_to_toml(const DaggerConfig& c) {
  std::ostringstream os;
  os.precision(17);
  auto b = [](bool v) { return v ? "true" : "false"; };
  os << "# alvinn dagger experiment (see drive/dagger_config.h for every key)\n"
     << "[run]\nseed = " << c.seed << "\nworkers = " << c.workers << "\n\n"
     << "[scenarios]\ntrain = " << toml_strings(c.train_scenarios)
     << "\nheldout = " << toml_strings(c.heldout_scenarios) << "\n\n"
     << "[episodes]\nper_iteration = " << c.episodes_per_iteration
     << "\nlength_m = " << c.episode_length_m << "\neval_episodes = " << c.eval_episodes
     << "\neval_length_m = " << c.eval_length_m << "\ntraffic = " << c.traffic_vehicles << "\n\n"
     << "[dagger]\niterations = " << c.iterations << "\nbeta = \"" << beta_kind_name(c.beta.kind)
     << "\"\nbeta_p = " << c.beta.p << "\nbeta_iterations_to_zero = " << c.beta.iterations_to_zero
     << "\nwarm_start = " << b(c.warm_start) << "\nstop_disagreement = " << c.stop_disagreement
     << "\nstop_param_change = " << c.stop_param_change << "\n\n"
     << "[training]\nlearner = " << toml_string(c.learner) << "\nmlp = " << toml_string(c.mlp)
     << "\nepochs = " << c.epochs << "\nmlp_epochs = " << c.mlp_epochs << "\nbatch = " << c.batch
     << "\nlearning_rate = " << c.learning_rate << "\nmlp_learning_rate = " << c.mlp_learning_rate
     << "\nvalidation_fraction = " << c.validation_fraction << "\nbalance = " << b(c.balance)
     << "\nmirror = " << b(c.mirror) << "\npixel_normalisation = " << b(c.pixel_normalisation)
     << "\nmlp_pixel_normalisation = " << b(c.mlp_pixel_normalisation) << "\n\n"
     << "[recovery]\nshift_m = " << toml_numbers(c.recovery.shift_m)
     << "\nyaw_deg = " << toml_numbers(c.recovery.yaw_deg)
     << "\nevery_steps = " << c.recovery.every_steps << "\n\n"
     << "[baselines]\nbc = " << b(c.baseline_bc) << "\nbc_recovery = " << b(c.baseline_bc_recovery)
     << "\n";
  return os.str();
}

}  // namespace alvinn::drive
