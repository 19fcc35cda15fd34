#include "tools/report/dagger_report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/error.h"
#include "common/text_file.h"
#include "drive/dagger/dagger_steps.h"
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

drive::SurvivalCurve evaluation_survival(const drive::EvalSummary& e, double horizon_m) {
  std::vector<drive::EpisodeMetrics> eps;
  for (const auto& sc : e.scenarios) eps.insert(eps.end(), sc.episodes.begin(), sc.episodes.end());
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

ReportTable first_intervention_table(const drive::DaggerSummary& s, double horizon_m) {
  ReportTable t{{"policy", "set", "episodes", "with an intervention",
                 "mean m (KM, to " + fmt("%.0f", horizon_m) + " m)", "median m (KM)",
                 "plain mean m", "no distance recorded"},
                {}};
  for (const auto& p : s.policies) {
    for (int h = 0; h < 2; ++h) {
      const auto c = evaluation_survival(h ? p.heldout : p.validation, horizon_m);
      t.rows.push_back({p.name, h ? "held-out" : "validation", std::to_string(c.episodes),
                        std::to_string(c.events), metres(c.restricted_mean_m), metres(c.median_m),
                        metres(c.plain_mean_m), std::to_string(c.unknown)});
    }
  }
  return t;
}

void write_survival_charts(const fs::path& run_dir, const drive::DaggerConfig& c,
                           const drive::DaggerSummary& s) {
  for (bool heldout : {true, false}) {
    std::vector<ChartSeries> series;
    for (std::size_t i = 0; i < s.policies.size(); ++i) {
      const auto& p = s.policies[i];
      const auto curve = evaluation_survival(heldout ? p.heldout : p.validation, c.eval_length_m);
      series.push_back(survival_series(p.name, curve, policy_rgb(i)));
    }
    ChartSpec spec;
    spec.title = std::string("Episodes without an intervention vs distance, ") +
                 (heldout ? "held-out" : "validation") + " (Kaplan-Meier)";
    spec.x_label = "distance driven [km]";
    spec.y_label = "episodes without an intervention [%]";
    const std::string name = heldout ? "dagger_survival" : "dagger_survival_validation";
    write_line_chart((run_dir / (name + ".png")).string(), spec, series,
                     (run_dir / (name + ".svg")).string());
  }
}

std::string dagger_results_table(const drive::DaggerSummary& s) {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %8s | %9s %9s %9s | %9s %9s %9s\n", "policy", "labels",
                "val km", "int/km", "auton %", "held km", "int/km", "auton %");
  os << line;
  for (const auto& p : s.policies) {
    std::snprintf(line, sizeof line, "%-22s %8zu | %9.2f %9.2f %9.2f | %9.2f %9.2f %9.2f\n",
                  p.name.c_str(), p.labels, p.validation.total.km(),
                  p.validation.total.interventions_per_km(), p.validation.total.autonomy_pct(),
                  p.heldout.total.km(), p.heldout.total.interventions_per_km(),
                  p.heldout.total.autonomy_pct());
    os << line;
  }
  return os.str();
}

void write_dagger_report(const fs::path& run_dir, const drive::DaggerConfig& c,
                         const drive::DaggerSummary& s) {
  const auto* bc = find_policy(s, "BC");
  const auto* bcr = find_policy(s, "BC + recovery");
  const auto* dg = find_policy(s, "DAgger " + c.learner);
  const auto* mlp = c.mlp.empty() ? nullptr : find_policy(s, "DAgger " + c.mlp);

  // Interventions/km and autonomy against iteration, baselines as dashed lines.
  std::vector<double> it;
  for (const auto& m : s.iterations) it.push_back(m.iteration);
  auto per_iter = [&](bool heldout, bool autonomy) {
    std::vector<double> y;
    for (const auto& m : s.iterations) {
      const auto& t = (heldout ? m.heldout : m.validation).total;
      y.push_back(autonomy ? t.autonomy_pct() : t.interventions_per_km());
    }
    return y;
  };
  auto flat = [&](const drive::PolicyResult* p, bool autonomy, const std::string& label,
                  unsigned rgb) {
    ChartSeries b;
    b.label = label;
    b.rgb = rgb;
    b.dashed = true;
    b.markers = false;
    const double v =
        autonomy ? p->heldout.total.autonomy_pct() : p->heldout.total.interventions_per_km();
    b.x = {it.front(), std::max(it.back(), it.front() + 1)};
    b.y = {v, v};
    return b;
  };
  for (bool autonomy : {false, true}) {
    std::vector<ChartSeries> series;
    series.push_back({"DAgger " + c.learner + " held-out", it, per_iter(true, autonomy), 0x1f77b4});
    series.push_back(
        {"DAgger " + c.learner + " validation", it, per_iter(false, autonomy), 0x2ca02c});
    if (bc) series.push_back(flat(bc, autonomy, "BC held-out (same labels)", 0xd62728));
    if (bcr) series.push_back(flat(bcr, autonomy, "BC + recovery held-out", 0xff7f0e));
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
  intro << "; held-out scenarios:";
  for (const auto& n : c.heldout_scenarios) intro << " " << n;
  intro << ". Learner `" << c.learner << "`, beta schedule " << drive::beta_kind_name(c.beta.kind)
        << ", " << s.iterations.size() << " iteration(s), best on validation: iteration "
        << s.best_iteration << ". Evaluation drives with beta = 0; validation = training scenarios "
        << "on other seeds (" << c.eval_episodes << " episodes each, " << c.eval_length_m
        << " m), held-out = the held-out scenarios. Baselines are trained on the same number of "
        << "expert labels as DAgger's final aggregate (recovery views count as labels).";
  doc.paragraph(intro.str());
  doc.heading("Results");
  doc.pre(dagger_results_table(s));
  if (bc && dg) {
    const double b = bc->heldout.total.interventions_per_km();
    const double d = dg->heldout.total.interventions_per_km();
    const bool ratio_ok = b > 0 ? d <= b / 3.0 : d == 0;
    doc.paragraph("Targets (measured, held-out):");
    std::vector<std::string> targets = {
        "BC has interventions on the held-out evaluation: " +
            std::string(bc->heldout.total.interventions > 0 ? "yes" : "**no**") + " (" +
            std::to_string(bc->heldout.total.interventions) + ").",
        "DAgger interventions/km <= 1/3 of BC's: " + std::string(ratio_ok ? "met" : "**missed**") +
            " (" + fmt("%.2f", d) + " vs " + fmt("%.2f", b) + ").",
        "DAgger autonomy >= 99%: " +
            std::string(dg->heldout.total.autonomy_pct() >= 99 ? "met" : "**missed**") + " (" +
            fmt("%.2f", dg->heldout.total.autonomy_pct()) + "%)."};
    if (mlp && !mlp->validation.scenarios.empty()) {
      const auto& d0 = mlp->validation.scenarios.front();
      targets.push_back(
          "ALVINN MLP autonomy >= 95% on the default track (" + d0.scenario +
          ", validation seeds): " + (d0.total.autonomy_pct() >= 95 ? "met" : "**missed**") + " (" +
          fmt("%.2f", d0.total.autonomy_pct()) + "%).");
    }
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
  doc.chart("survival, held-out", "dagger_survival.png", "dagger_survival.svg");
  doc.chart("survival, validation", "dagger_survival_validation.png",
            "dagger_survival_validation.svg");
  doc.heading("Iterations");
  ReportTable iterations{
      {"iter", "beta", "new labels", "aggregate", "disagreement", "param change", "train s",
       "val int/km", "val autonomy %", "held-out int/km", "held-out autonomy %"},
      {}};
  for (const auto& m : s.iterations) {
    iterations.rows.push_back({std::to_string(m.iteration), fmt("%.3f", m.beta),
                               std::to_string(m.new_labels), std::to_string(m.total_labels),
                               fmt("%.3f", m.disagreement), fmt("%.4f", m.train.param_change),
                               fmt("%.1f", m.train.seconds),
                               fmt("%.2f", m.validation.total.interventions_per_km()),
                               fmt("%.2f", m.validation.total.autonomy_pct()),
                               fmt("%.2f", m.heldout.total.interventions_per_km()),
                               fmt("%.2f", m.heldout.total.autonomy_pct())});
  }
  doc.table(iterations);
  doc.paragraph("Stop: " + s.iterations.back().stop_reason + ".");
  doc.heading("Per scenario");
  ReportTable scenarios{{"policy", "set", "scenario", "km", "interventions", "int/km", "autonomy %",
                         "mean abs offset m"},
                        {}};
  for (const auto& p : s.policies) {
    for (int h = 0; h < 2; ++h) {
      for (const auto& sc : (h ? p.heldout : p.validation).scenarios) {
        scenarios.rows.push_back(
            {p.name, h ? "held-out" : "validation", sc.scenario, fmt("%.2f", sc.total.km()),
             std::to_string(sc.total.interventions), fmt("%.2f", sc.total.interventions_per_km()),
             fmt("%.2f", sc.total.autonomy_pct()), fmt("%.3f", sc.total.mean_abs_offset_m())});
      }
    }
  }
  doc.table(scenarios);
  write_file_atomically(run_dir / "report.md", doc.markdown());
  write_file_atomically(run_dir / "report.html", doc.html("DAgger run report", run_dir));
}

}  // namespace alvinn::tools
