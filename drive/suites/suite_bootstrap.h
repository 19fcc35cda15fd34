#pragma once
// Confidence intervals for the leaderboard's figures by bootstrap over a suite's episodes,
// seeded (the same episodes give the same intervals, bit for bit), and the paired bootstrap
// of the difference between two entries over the suite's shared episodes, which decides
// where two entries cannot be told apart. docs/SCORING.md ("Confidence intervals", scoring
// method version 2) is the definition.

#include <cstdint>
#include <vector>

#include "drive/suites/suite_score.h"

namespace alvinn::drive {

// Resamples and seed of the board (docs/SCORING.md). The generator is SplitMix64 and an
// index is (x * n) >> 64 of a 64-bit draw x, so the sequence is the same on every platform
// and standard library.
struct BootstrapSpec {
  int resamples = 2000;
  std::uint64_t seed = 16;
  double level = 0.95;  // two-sided; percentile interval
};

// The figures shown with an interval.
enum class Figure {
  kDrivingScore,
  kRouteCompletion,
  kPenalty,
  kInterventionsPerKm,
  kAutonomyPct,
  kFirstInterventionM,  // restricted mean distance to the first intervention
};
inline constexpr Figure kAllFigures[] = {Figure::kDrivingScore, Figure::kRouteCompletion,
                                         Figure::kPenalty,      Figure::kInterventionsPerKm,
                                         Figure::kAutonomyPct,  Figure::kFirstInterventionM};

// The figure of an aggregate.
double figure_of(const AggregateScore& a, Figure f);
// Its key in JSON ("driving_score", ...).
const char* figure_key(Figure f);

struct Interval {
  double value = 0;  // on all the episodes
  double low = 0, high = 0;
};

// Intervals of every figure (kAllFigures order) of `episodes`: each resample draws as many
// episodes with replacement and aggregates them with aggregate_scores.
std::vector<Interval> bootstrap_intervals(const std::vector<ScoredEpisode>& episodes,
                                          const BootstrapSpec& spec = {});

// The paired bootstrap of figure(a) - figure(b): both resampled with the same episode
// indices (a[i] and b[i] are the same suite episode). Throws alvinn::Error when the sizes
// differ.
Interval paired_difference(const std::vector<ScoredEpisode>& a, const std::vector<ScoredEpisode>& b,
                           Figure f, const BootstrapSpec& spec = {});

// Rank ranges of entries given in ranking order: entry i ranks from 1 + (entries clearly
// better) to n - (entries clearly worse), "clearly" meaning the paired difference interval of
// `f` excludes 0 (higher is better for every figure but interventions/km). Entries whose
// range has more than one rank cannot be told apart from a neighbour.
struct RankRange {
  int best = 1, worst = 1;
};
std::vector<RankRange> rank_ranges(const std::vector<std::vector<ScoredEpisode>>& entries,
                                   Figure f = Figure::kDrivingScore,
                                   const BootstrapSpec& spec = {});

}  // namespace alvinn::drive
