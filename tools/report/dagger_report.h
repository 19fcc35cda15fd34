#pragma once
// The report of a DAgger run: report.md with the results table and per-iteration metrics,
// the same as a self-contained report.html (charts inlined as SVG), and plots as PNG and SVG
// (interventions/km and autonomy against iteration with the behaviour-cloning baselines; |lateral
// offset| over time for BC and DAgger on the same held-out episode).

#include <filesystem>
#include <string>
#include <vector>

#include "drive/dagger/dagger.h"
#include "drive/dagger/dagger_config.h"
#include "drive/suites/survival.h"
#include "tools/report/line_chart.h"
#include "tools/report/report_doc.h"

namespace alvinn::tools {

// One row of the results: validation, or one held-out set (never pooled with another).
struct EvalRow {
  std::string set;  // "validation", "held-out NAME" ("held-out" without sets)
  drive::EpisodeMetrics m;
};

// A policy's rows: validation, then each held-out set in the config's order.
std::vector<EvalRow> eval_rows(const drive::PolicyResult& p);

// Turn success as a percentage with one decimal, "-" without junction turns.
std::string turn_success_text(const drive::EpisodeMetrics& m);

// The final results as a fixed-width text table (also embedded in report.md): one line per
// policy and set (validation, each held-out set), with interventions/km, autonomy, junction
// turns, turn success and route completion.
std::string dagger_results_table(const drive::DaggerSummary& s);

// Where on the planned path the interventions happened (EpisodeMetrics' places), one line
// per policy and set like dagger_results_table: interventions, then in a junction's command
// window turning / straight, in a lane change of the path, lane following on a curve / a
// straight (and how many have no place: results written before the places existed).
std::string dagger_places_table(const drive::DaggerSummary& s);

// Writes RUN/report.md, RUN/report.html, and as .png and .svg RUN/dagger_iterations,
// RUN/dagger_autonomy, RUN/dagger_lateral_offset (first held-out episode) and
// RUN/dagger_lateral_offset_validation (first validation episode). Throws
// alvinn::Error naming a file it cannot write.
// Compounding errors (issue 16): the Kaplan–Meier curve of the distance to the first
// intervention of an evaluation's episodes (censored at their distance when they had none),
// restricted to `horizon_m` (the evaluation length). With `set`, only the scenarios of that
// held-out set (drive::ScenarioEval::set; never pooled with another set).
drive::SurvivalCurve evaluation_survival(const drive::EvalSummary& e, double horizon_m,
                                         const std::string* set = nullptr);

// The held-out sets of the run's evaluations, in order ("" for a run without named sets).
std::vector<std::string> survival_sets(const drive::DaggerSummary& s);
// The chart's file stem: dagger_survival_validation (set null), dagger_survival (set ""),
// dagger_survival_NAME (other characters than letters, digits and '-' as '_').
std::string survival_chart_name(const std::string* set);

// A survival curve as a chart series: the step line from (0, 1) to the horizon, in km.
ChartSeries survival_series(const std::string& label, const drive::SurvivalCurve& c, unsigned rgb);

// Per policy and set (validation, held-out): episodes, with an intervention, KM restricted
// mean and median distance to the first intervention, plain mean (censored at their distance).
ReportTable first_intervention_table(const drive::DaggerSummary& s, double horizon_m);

// RUN/dagger_survival_validation.{png,svg} and one chart per held-out set
// (survival_chart_name): share of episodes without an intervention against distance driven,
// one line per policy.
void write_survival_charts(const std::filesystem::path& run_dir, const drive::DaggerConfig& config,
                           const drive::DaggerSummary& s);

void write_dagger_report(const std::filesystem::path& run_dir, const drive::DaggerConfig& config,
                         const drive::DaggerSummary& s);

}  // namespace alvinn::tools
