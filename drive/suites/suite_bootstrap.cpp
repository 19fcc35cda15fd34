#include "drive/suites/suite_bootstrap.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace alvinn::drive {
namespace {

struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::size_t index(std::size_t n) {
    return static_cast<std::size_t>((static_cast<unsigned __int128>(next()) * n) >> 64);
  }
};

// The resample indices of draw r (every caller draws the same ones for the same spec).
std::vector<std::vector<std::size_t>> draws(std::size_t n, const BootstrapSpec& spec) {
  SplitMix64 g{spec.seed};
  std::vector<std::vector<std::size_t>> out(static_cast<std::size_t>(std::max(0, spec.resamples)));
  for (auto& d : out) {
    d.resize(n);
    for (auto& i : d) i = g.index(n);
  }
  return out;
}

// Percentile q in [0, 1] of sorted values, linear between neighbours.
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

Interval interval(double value, std::vector<double> samples, double level) {
  std::sort(samples.begin(), samples.end());
  const double a = 0.5 * (1.0 - level);
  return {value, quantile(samples, a), quantile(samples, 1.0 - a)};
}

std::vector<ScoredEpisode> pick(const std::vector<ScoredEpisode>& e,
                                const std::vector<std::size_t>& idx) {
  std::vector<ScoredEpisode> out;
  out.reserve(idx.size());
  for (std::size_t i : idx) out.push_back(e[i]);
  return out;
}

}  // namespace

double figure_of(const AggregateScore& a, Figure f) {
  switch (f) {
    case Figure::kDrivingScore:
      return a.driving_score;
    case Figure::kRouteCompletion:
      return a.route_completion;
    case Figure::kPenalty:
      return a.penalty;
    case Figure::kInterventionsPerKm:
      return a.interventions_per_km;
    case Figure::kAutonomyPct:
      return a.autonomy_pct;
    case Figure::kFirstInterventionM:
      return a.first_intervention_m;
  }
  return 0;
}

const char* figure_key(Figure f) {
  switch (f) {
    case Figure::kDrivingScore:
      return "driving_score";
    case Figure::kRouteCompletion:
      return "route_completion";
    case Figure::kPenalty:
      return "penalty";
    case Figure::kInterventionsPerKm:
      return "interventions_per_km";
    case Figure::kAutonomyPct:
      return "autonomy_pct";
    case Figure::kFirstInterventionM:
      return "first_intervention_m";
  }
  return "";
}

std::vector<Interval> bootstrap_intervals(const std::vector<ScoredEpisode>& episodes,
                                          const BootstrapSpec& spec) {
  const AggregateScore all = aggregate_scores(episodes);
  std::vector<std::vector<double>> samples(std::size(kAllFigures));
  if (!episodes.empty()) {
    for (const auto& d : draws(episodes.size(), spec)) {
      const AggregateScore a = aggregate_scores(pick(episodes, d));
      for (std::size_t k = 0; k < std::size(kAllFigures); ++k)
        samples[k].push_back(figure_of(a, kAllFigures[k]));
    }
  }
  std::vector<Interval> out;
  for (std::size_t k = 0; k < std::size(kAllFigures); ++k)
    out.push_back(interval(figure_of(all, kAllFigures[k]), samples[k], spec.level));
  return out;
}

Interval paired_difference(const std::vector<ScoredEpisode>& a, const std::vector<ScoredEpisode>& b,
                           Figure f, const BootstrapSpec& spec) {
  if (a.size() != b.size()) {
    throw Error("paired bootstrap", "entries have " + std::to_string(a.size()) + " and " +
                                        std::to_string(b.size()) + " episodes, not the same ones");
  }
  const double value = figure_of(aggregate_scores(a), f) - figure_of(aggregate_scores(b), f);
  std::vector<double> samples;
  if (!a.empty()) {
    for (const auto& d : draws(a.size(), spec)) {
      samples.push_back(figure_of(aggregate_scores(pick(a, d)), f) -
                        figure_of(aggregate_scores(pick(b, d)), f));
    }
  }
  return interval(value, std::move(samples), spec.level);
}

std::vector<RankRange> rank_ranges(const std::vector<std::vector<ScoredEpisode>>& entries, Figure f,
                                   const BootstrapSpec& spec) {
  const int n = static_cast<int>(entries.size());
  std::vector<RankRange> out(entries.size());
  const bool lower_better = f == Figure::kInterventionsPerKm;
  std::vector<int> better(entries.size(), 0), worse(entries.size(), 0);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const Interval d = paired_difference(entries[i], entries[j], f, spec);  // i - j
      const bool i_higher = d.low > 0, j_higher = d.high < 0;
      const bool i_better = lower_better ? j_higher : i_higher;
      const bool j_better = lower_better ? i_higher : j_higher;
      if (i_better) {
        ++better[j];
        ++worse[i];
      } else if (j_better) {
        ++better[i];
        ++worse[j];
      }
    }
  }
  for (int i = 0; i < n; ++i) out[i] = {1 + better[i], n - worse[i]};
  return out;
}

}  // namespace alvinn::drive
