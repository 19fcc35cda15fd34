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

// Writes RUN/report.md, RUN/report.html, and as .png and .svg RUN/dagger_iterations,
// RUN/dagger_autonomy, RUN/dagger_lateral_offset (first held-out episode) and
// RUN/dagger_lateral_offset_validation (first validation episode). Throws
// alvinn::Error naming a file it cannot write.
void write_dagger_report(const std::filesystem::path& run_dir, const drive::DaggerConfig& config,
                         const drive::DaggerSummary& s);

}  // namespace alvinn::tools
