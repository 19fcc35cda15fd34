#include "tools/report/dagger_report.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <utility>
#include <sstream>

#include "common/error.h"
#include "common/text_file.h"
#include "drive/dagger/dagger_steps.h"
#include "drive/episodes/stats.h"
#include "drive/world/generated_networks.h"
#include "drive/world/scenario.h"
#include "tools/report/line_chart.h"
#include "tools/report/report_doc.h"

namespace fs = std::filesystem;

namespace alvinn::tools {
namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

const drive::PolicyResult* find_policy(const drive::DaggerSummary& s, const std::string& prefix) {
  for (const auto& p : s.policies) {
    if (p.name.rfind(prefix, 0) == 0) return &p;
  }
  return nullptr;
}

// |offset| of an evaluation's first episode as a chart series.
ChartSeries offset_series(const std::string& label, const drive::EvalSummary& e, unsigned rgb) {
  ChartSeries s;
  s.label = label;
  s.rgb = rgb;
  s.markers = false;
  s.x = e.first_time_s;
  for (double o : e.first_offset_m) s.y.push_back(std::fabs(o));
  return s;
}

constexpr unsigned kPalette[] = {0xd62728, 0xff7f0e, 0x1f77b4, 0x9467bd,
                                 0x2ca02c, 0x8c564b, 0xe377c2, 0x7f7f7f};

// A policy's colour: BC red, BC + recovery orange, then the others in turn.
unsigned policy_rgb(std::size_t i) { return kPalette[i % std::size(kPalette)]; }

std::string metres(double m) { return m < 0 ? std::string("—") : fmt("%.0f", m); }

}  // namespace

drive::SurvivalCurve evaluation_survival(const drive::EvalSummary& e, double horizon_m,
                                         const std::string* set) {
  std::vector<drive::EpisodeMetrics> eps;
  for (const auto& sc : e.scenarios) {
    if (set && sc.set != *set) continue;
    eps.insert(eps.end(), sc.episodes.begin(), sc.episodes.end());
  }
  int unknown = 0;
  auto obs = drive::survival_observations(eps, &unknown);
  drive::SurvivalCurve c = drive::kaplan_meier(std::move(obs), horizon_m);
  c.unknown = unknown;
  return c;
}

ChartSeries survival_series(const std::string& label, const drive::SurvivalCurve& c, unsigned rgb) {
  ChartSeries s;
  s.label = label;
  s.rgb = rgb;
  s.markers = false;
  double prev = 1;
  for (std::size_t k = 0; k < c.distance_m.size(); ++k) {
    const double x = c.distance_m[k] / 1000.0;
    if (k > 0) {
      s.x.push_back(x);
      s.y.push_back(prev);
    }
    s.x.push_back(x);
    s.y.push_back(c.survival[k] * 100.0);
    prev = c.survival[k] * 100.0;
  }
  const double end = std::max(c.horizon_m, c.distance_m.back()) / 1000.0;
  s.x.push_back(end);
  s.y.push_back(prev);
  return s;
}

std::vector<std::string> survival_sets(const drive::DaggerSummary& s) {
  std::vector<std::string> sets;
  if (s.policies.empty()) return sets;
  for (const auto& set : drive::per_set(s.policies.front().heldout)) sets.push_back(set.name);
  return sets;
}

std::string survival_chart_name(const std::string* set) {
  if (!set) return "dagger_survival_validation";
  if (set->empty()) return "dagger_survival";
  std::string name = "dagger_survival_";
  for (char ch : *set) name += std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' ? ch : '_';
  return name;
}

ReportTable first_intervention_table(const drive::DaggerSummary& s, double horizon_m) {
  ReportTable t{{"policy", "set", "episodes", "with an intervention",
                 "mean m (KM, to " + fmt("%.0f", horizon_m) + " m)", "median m (KM)",
                 "plain mean m", "no distance recorded"},
                {}};
  const auto sets = survival_sets(s);
  for (const auto& p : s.policies) {
    auto row = [&](const std::string& label, const drive::SurvivalCurve& c) {
      t.rows.push_back({p.name, label, std::to_string(c.episodes), std::to_string(c.events),
                        metres(c.restricted_mean_m), metres(c.median_m), metres(c.plain_mean_m),
                        std::to_string(c.unknown)});
    };
    row("validation", evaluation_survival(p.validation, horizon_m));
    for (const auto& set : sets) {
      row(set.empty() ? "held-out" : "held-out " + set,
          evaluation_survival(p.heldout, horizon_m, &set));
    }
  }
  return t;
}

void write_survival_charts(const fs::path& run_dir, const drive::DaggerConfig& c,
                           const drive::DaggerSummary& s) {
  const auto sets = survival_sets(s);
  std::vector<const std::string*> which = {nullptr};
  for (const auto& set : sets) which.push_back(&set);
  for (const std::string* set : which) {
    std::vector<ChartSeries> series;
    for (std::size_t i = 0; i < s.policies.size(); ++i) {
      const auto& p = s.policies[i];
      const auto curve = set ? evaluation_survival(p.heldout, c.eval_length_m, set)
                             : evaluation_survival(p.validation, c.eval_length_m);
      series.push_back(survival_series(p.name, curve, policy_rgb(i)));
    }
    ChartSpec spec;
    const std::string what =
        !set ? "validation" : (set->empty() ? "held-out" : "held-out " + *set);
    spec.title = "Episodes without an intervention vs distance, " + what + " (Kaplan-Meier)";
    spec.x_label = "distance driven [km]";
    spec.y_label = "episodes without an intervention [%]";
    const std::string name = survival_chart_name(set);
    write_line_chart((run_dir / (name + ".png")).string(), spec, series,
                     (run_dir / (name + ".svg")).string());
  }
}

std::vector<EvalRow> eval_rows(const drive::PolicyResult& p) {
  std::vector<EvalRow> rows = {{"validation", p.validation.total}};
  for (const auto& set : drive::per_set(p.heldout)) {
    rows.push_back({set.name.empty() ? "held-out" : "held-out " + set.name, set.total});
  }
  return rows;
}

std::string turn_success_text(const drive::EpisodeMetrics& m) {
  if (m.junction_turns == 0) return "-";
  return fmt("%.1f", 100.0 * m.turn_success());
}

std::string dagger_results_table(const drive::DaggerSummary& s) {
  std::ostringstream os;
  char line[320];
  std::snprintf(line, sizeof line, "%-22s %8s | %-20s %8s %8s %8s %6s %7s %7s\n", "policy",
                "labels", "set", "km", "int/km", "auton %", "turns", "turn %", "route %");
  os << line;
  for (const auto& p : s.policies) {
    bool first = true;
    for (const auto& r : eval_rows(p)) {
      const std::string labels = first ? std::to_string(p.labels) : "";
      std::snprintf(line, sizeof line, "%-22s %8s | %-20s %8.2f %8.2f %8.2f %6d %7s %7.1f\n",
                    first ? p.name.c_str() : "", labels.c_str(), r.set.c_str(), r.m.km(),
                    r.m.interventions_per_km(), r.m.autonomy_pct(), r.m.junction_turns,
                    turn_success_text(r.m).c_str(), 100.0 * r.m.route_completion());
      os << line;
      first = false;
    }
  }
  return os.str();
}

std::string dagger_places_table(const drive::DaggerSummary& s) {
  std::ostringstream os;
  char line[320];
  std::snprintf(line, sizeof line, "%-22s | %-20s %6s %6s %6s %6s %6s %6s %6s\n", "policy", "set",
                "int", "turn", "j-str", "lane-c", "curve", "str-rd", "none");
  os << line;
  for (const auto& p : s.policies) {
    bool first = true;
    for (const auto& r : eval_rows(p)) {
      const drive::EpisodeMetrics& m = r.m;
      std::snprintf(line, sizeof line, "%-22s | %-20s %6d %6d %6d %6d %6d %6d %6d\n",
                    first ? p.name.c_str() : "", r.set.c_str(), m.interventions,
                    m.interventions_turn, m.interventions_junction_straight,
                    m.interventions_lane_change, m.interventions_curve,
                    m.interventions_straight_road, m.interventions - m.interventions_by_place());
      os << line;
      first = false;
    }
  }
  return os.str();
}

void write_dagger_report(const fs::path& run_dir, const drive::DaggerConfig& c,
                         const drive::DaggerSummary& s) {
  const auto* bc = find_policy(s, "BC");
  const auto* bcr = find_policy(s, "BC + recovery");
  const auto* dg = find_policy(s, "DAgger " + c.learner);
  const auto* mlp = c.mlp.empty() ? nullptr : find_policy(s, "DAgger " + c.mlp);
  // The held-out sets' names, as the evaluations carry them (one entry "" without sets).
  std::vector<std::string> sets;
  if (!s.iterations.empty()) {
    for (const auto& set : drive::per_set(s.iterations.front().heldout)) sets.push_back(set.name);
  }
  const auto set_total = [](const drive::EvalSummary& e, const std::string& name) {
    for (const auto& set : drive::per_set(e))
      if (set.name == name) return set.total;
    return drive::EpisodeMetrics{};
  };
  const auto held_label = [](const std::string& name) {
    return name.empty() ? std::string("held-out") : "held-out " + name;
  };
  const unsigned kSetRgb[] = {0x1f77b4, 0x9467bd, 0x8c564b, 0xe377c2, 0x17becf, 0xbcbd22};
  const auto set_rgb = [&](std::size_t i) { return kSetRgb[i % std::size(kSetRgb)]; };

  // Interventions/km and autonomy against iteration (one line per held-out set), baselines as
  // dashed lines.
  std::vector<double> it;
  for (const auto& m : s.iterations) it.push_back(m.iteration);
  auto per_iter = [&](const std::string* set, bool autonomy) {
    std::vector<double> y;
    for (const auto& m : s.iterations) {
      const drive::EpisodeMetrics t = set ? set_total(m.heldout, *set) : m.validation.total;
      y.push_back(autonomy ? t.autonomy_pct() : t.interventions_per_km());
    }
    return y;
  };
  auto flat = [&](const drive::PolicyResult* p, const std::string& set, bool autonomy,
                  const std::string& label, unsigned rgb) {
    ChartSeries b;
    b.label = label;
    b.rgb = rgb;
    b.dashed = true;
    b.markers = false;
    const drive::EpisodeMetrics t = set_total(p->heldout, set);
    const double v = autonomy ? t.autonomy_pct() : t.interventions_per_km();
    b.x = {it.front(), std::max(it.back(), it.front() + 1)};
    b.y = {v, v};
    return b;
  };
  for (bool autonomy : {false, true}) {
    std::vector<ChartSeries> series;
    for (std::size_t k = 0; k < sets.size(); ++k) {
      series.push_back({"DAgger " + c.learner + " " + held_label(sets[k]), it,
                        per_iter(&sets[k], autonomy), set_rgb(k)});
    }
    series.push_back(
        {"DAgger " + c.learner + " validation", it, per_iter(nullptr, autonomy), 0x2ca02c});
    for (const auto& set : sets) {
      const std::string what = set.empty() ? "" : " " + set;
      if (bc) series.push_back(flat(bc, set, autonomy, "BC" + what + " (same labels)", 0xd62728));
      if (bcr) series.push_back(flat(bcr, set, autonomy, "BC + recovery" + what, 0xff7f0e));
    }
    ChartSpec spec;
    spec.title =
        autonomy ? "Autonomy vs DAgger iteration" : "Interventions per km vs DAgger iteration";
    spec.x_label = "iteration";
    spec.y_label = autonomy ? "autonomy [%]" : "interventions / km";
    spec.y_from_zero = !autonomy;
    spec.integer_x = true;
    const std::string name = autonomy ? "dagger_autonomy" : "dagger_iterations";
    write_line_chart((run_dir / (name + ".png")).string(), spec, series,
                     (run_dir / (name + ".svg")).string());
  }
  // The same first episode of each set for every policy (same seed, same traffic).
  for (bool heldout : {true, false}) {
    auto eval = [&](const drive::PolicyResult* p) -> const drive::EvalSummary& {
      return heldout ? p->heldout : p->validation;
    };
    std::vector<ChartSeries> series;
    if (bc) series.push_back(offset_series("BC", eval(bc), 0xd62728));
    if (bcr) series.push_back(offset_series("BC + recovery", eval(bcr), 0xff7f0e));
    if (dg) series.push_back(offset_series("DAgger " + c.learner, eval(dg), 0x1f77b4));
    const auto& first = eval(&s.policies.front());
    const std::string where =
        first.scenarios.empty() ? std::string("?") : first.scenarios.front().scenario;
    ChartSpec spec;
    spec.title = std::string("|lateral offset|, first ") + (heldout ? "held-out" : "validation") +
                 " episode (" + where + ")";
    spec.x_label = "time [s]";
    spec.y_label = "|offset| [m]";
    const std::string name = heldout ? "dagger_lateral_offset" : "dagger_lateral_offset_validation";
    write_line_chart((run_dir / (name + ".png")).string(), spec, series,
                     (run_dir / (name + ".svg")).string());
  }

  ReportDoc doc;
  doc.heading("DAgger run report", 1);
  std::ostringstream intro;
  intro << "Training scenarios:";
  for (const auto& n : c.train_scenarios) intro << " " << n;
  const auto held = drive::heldout_sets_of(c);
  if (held.empty()) {
    intro << "; no held-out sets: held-out = the training scenarios on fresh seeds";
  }
  for (const auto& set : held) {
    intro << "; held-out set " << set.name << ":";
    for (const auto& n : set.scenarios) intro << " " << n;
  }
  intro << ". Learner `" << c.learner << "`, bins " << c.bins << ", beta schedule "
        << drive::beta_kind_name(c.beta.kind) << ", " << s.iterations.size()
        << " iteration(s), best on validation: iteration " << s.best_iteration
        << ". Evaluation drives with beta = 0; validation = training scenarios on other seeds ("
        << c.eval_episodes << " episodes each, " << c.eval_length_m
        << " m); each held-out set is reported on its own line, never pooled. Baselines are "
        << "trained on the same number of expert labels as DAgger's final aggregate (recovery "
        << "views count as labels). Turn success = share of the route's junction turns (junctions "
        << "with a choice) taken without a missed turn; route completion = share of the episode "
        << "driven before its first missed turn.";
  doc.paragraph(intro.str());
  doc.heading("Results");
  doc.pre(dagger_results_table(s));
  doc.heading("Where the interventions happened");
  doc.paragraph(
      "Each intervention by its place on the planned path (the car's centre): in a junction's "
      "command window turning (turn) or going straight (j-str), in a lane change of the path "
      "(lane-c), or lane following on a curve (|curvature| >= 0.01 1/m) or a straight (str-rd); "
      "windows and lane changes count 10 m past their end. none = results without places.");
  doc.pre(dagger_places_table(s));
  if (dg) {
    // Issue 16's targets, one line per held-out set.
    std::vector<std::string> targets;
    const auto met = [](bool ok) { return std::string(ok ? "met" : "**missed**"); };
    for (const auto& set : sets) {
      const drive::EpisodeMetrics d = set_total(dg->heldout, set);
      const bool turns_ok = d.junction_turns == 0 || d.turn_success() >= 0.98;
      targets.push_back(
          "DAgger " + held_label(set) + ": autonomy >= 99%: " + met(d.autonomy_pct() >= 99) +
          " (" + fmt("%.2f", d.autonomy_pct()) + "%); <= 0.5 int/km: " +
          met(d.interventions_per_km() <= 0.5) + " (" + fmt("%.2f", d.interventions_per_km()) +
          "); turn success >= 98%: " + met(turns_ok) + " (" + turn_success_text(d) + "% of " +
          std::to_string(d.junction_turns) + " turns); route completion >= 98%: " +
          met(d.route_completion() >= 0.98) + " (" + fmt("%.1f", 100.0 * d.route_completion()) +
          "%).");
      for (const auto& [base, factor] :
           {std::pair{bc, 3.0}, std::pair{bcr, 2.0}}) {
        if (!base) continue;
        const double b = set_total(base->heldout, set).interventions_per_km();
        const double x = d.interventions_per_km();
        targets.push_back(base->name + " " + held_label(set) + ": int/km >= " +
                          fmt("%.0f", factor) + "x DAgger's: " +
                          met(x > 0 ? b >= factor * x : b > 0) + " (" + fmt("%.2f", b) + " vs " +
                          fmt("%.2f", x) + ")" + (x == 0 && b == 0 ? ", both 0" : "") + ".");
      }
    }
    if (mlp) {
      // The built-in (hand-made) tracks among the training scenarios, on validation seeds.
      drive::EpisodeMetrics t;
      std::string names;
      for (std::size_t i = 0;
           i < c.train_scenarios.size() && i < mlp->validation.scenarios.size(); ++i) {
        const auto choice = drive::parse_scenario_choice(c.train_scenarios[i]);
        drive::GeneratedSpec g;
        if (drive::parse_generated_name(choice.scenario, g)) continue;
        drive::accumulate(t, mlp->validation.scenarios[i].total);
        names += (names.empty() ? "" : ", ") + mlp->validation.scenarios[i].scenario;
      }
      if (!names.empty()) {
        targets.push_back("ALVINN MLP autonomy >= 95% on the built-in tracks (" + names +
                          ", validation seeds): " + met(t.autonomy_pct() >= 95) + " (" +
                          fmt("%.2f", t.autonomy_pct()) + "%).");
      }
    }
    doc.paragraph("Targets (issue 16, measured, per held-out set):");
    doc.list(targets);
  }
  doc.chart("interventions per km", "dagger_iterations.png", "dagger_iterations.svg");
  doc.chart("autonomy", "dagger_autonomy.png", "dagger_autonomy.svg");
  doc.chart("lateral offset, held-out", "dagger_lateral_offset.png", "dagger_lateral_offset.svg");
  doc.chart("lateral offset, validation", "dagger_lateral_offset_validation.png",
            "dagger_lateral_offset_validation.svg");
  doc.paragraph(
      "An intervention resets the car on the lane centre (offset back to 0), so a sawtooth "
      "that reaches 1 m is a run of interventions.");
  write_survival_charts(run_dir, c, s);
  doc.heading("Compounding errors: distance to the first intervention");
  const std::string horizon = fmt("%.0f", c.eval_length_m);
  doc.paragraph(
      "Share of evaluation episodes still without an intervention after d km (Kaplan-Meier; an "
      "episode without any is censored at the distance it drove). The mean is the restricted "
      "mean up to the evaluation length (" + horizon + " m), so an episode "
      "without an intervention counts as reaching it; the plain mean puts censored episodes at "
      "their own distance (a lower bound). Errors that compound (behaviour cloning: T^2) show "
      "as a curve that falls early; DAgger's (T) stays up longer.");
  doc.table(first_intervention_table(s, c.eval_length_m));
  for (const auto& set : survival_sets(s)) {
    const std::string name = survival_chart_name(&set);
    doc.chart(set.empty() ? "survival, held-out" : "survival, held-out " + set, name + ".png",
              name + ".svg");
  }
  doc.chart("survival, validation", "dagger_survival_validation.png",
            "dagger_survival_validation.svg");
  doc.heading("Iterations");
  ReportTable iterations{{"iter", "beta", "new labels", "aggregate", "disagreement",
                          "param change", "train s", "val int/km", "val autonomy %"},
                         {}};
  for (const auto& set : sets) {
    iterations.header.push_back(held_label(set) + " int/km");
    iterations.header.push_back(held_label(set) + " autonomy %");
  }
  for (const auto& m : s.iterations) {
    std::vector<std::string> row = {std::to_string(m.iteration), fmt("%.3f", m.beta),
                                    std::to_string(m.new_labels), std::to_string(m.total_labels),
                                    fmt("%.3f", m.disagreement), fmt("%.4f", m.train.param_change),
                                    fmt("%.1f", m.train.seconds),
                                    fmt("%.2f", m.validation.total.interventions_per_km()),
                                    fmt("%.2f", m.validation.total.autonomy_pct())};
    for (const auto& set : sets) {
      const drive::EpisodeMetrics t = set_total(m.heldout, set);
      row.push_back(fmt("%.2f", t.interventions_per_km()));
      row.push_back(fmt("%.2f", t.autonomy_pct()));
    }
    iterations.rows.push_back(std::move(row));
  }
  doc.table(iterations);
  doc.paragraph("Stop: " + s.iterations.back().stop_reason + ".");
  doc.heading("Per scenario");
  ReportTable scenarios{{"policy", "set", "scenario", "km", "interventions", "int/km", "autonomy %",
                         "turns", "missed turns", "route %", "mean abs offset m"},
                        {}};
  for (const auto& p : s.policies) {
    for (int h = 0; h < 2; ++h) {
      for (const auto& sc : (h ? p.heldout : p.validation).scenarios) {
        scenarios.rows.push_back(
            {p.name, h ? held_label(sc.set) : "validation", sc.scenario,
             fmt("%.2f", sc.total.km()), std::to_string(sc.total.interventions),
             fmt("%.2f", sc.total.interventions_per_km()), fmt("%.2f", sc.total.autonomy_pct()),
             std::to_string(sc.total.junction_turns), std::to_string(sc.total.missed_junction_turns),
             fmt("%.1f", 100.0 * sc.total.route_completion()),
             fmt("%.3f", sc.total.mean_abs_offset_m())});
      }
    }
  }
  doc.table(scenarios);
  write_file_atomically(run_dir / "report.md", doc.markdown());
  write_file_atomically(run_dir / "report.html", doc.html("DAgger run report", run_dir));
}

}  // namespace alvinn::tools
