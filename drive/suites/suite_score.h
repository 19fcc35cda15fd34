#pragma once
// Scoring of benchmark episodes: route completion, the infraction penalty and the Driving
// Score in the CARLA leaderboard's form (route completion × product of penalties), plus the
// aggregate numbers of a set of episodes. docs/SCORING.md explains every number.

#include <string>
#include <vector>

#include "drive/episodes/monitor.h"
#include "drive/suites/suite.h"

namespace alvinn::drive {

// The score of one episode.
struct EpisodeScore {
  double route_completion = 0;  // [0, 1] distance driven / episode length (0 if it failed)
  double penalty = 1;           // (0, 1] product of the infraction factors
  double driving_score = 0;     // [0, 1] route_completion * penalty
};

// Scores one episode of `length_m` [m]; `ok` false (the worker died twice) scores zero.
// Rules 1: route completion = min(1, distance / length); penalty = collision^collisions ×
// intervention^interventions × lane_departure^departures. Rules 2 also multiply
// red_light^red lights × yield_failure^failures to yield × (1 - min(1, off_road_m / length)),
// and take the episode's route completion (which stops at its first missed turn), or the
// distance's share for metrics written before it existed.
EpisodeScore score_episode(const ScoringCoefficients& c, const EpisodeMetrics& m, double length_m,
                           bool ok);

// One scored episode, as the aggregate takes it.
struct ScoredEpisode {
  EpisodeMetrics metrics;
  EpisodeScore score;
  bool ok = false;
  double length_m = 0;  // [m] the episode's length (the first-intervention horizon; 0: unknown)
};

// Aggregate over a set of episodes: scores are means over episodes (CARLA averages over
// routes), counts are sums, rates come from the summed counts.
struct AggregateScore {
  int episodes = 0;
  int failed_episodes = 0;
  double driving_score = 0;     // [0, 1] mean over episodes
  double route_completion = 0;  // [0, 1] mean over episodes
  double penalty = 0;           // mean over episodes
  double km = 0;                // [km] driven in total
  int interventions = 0, collisions = 0, lane_departures = 0;
  int red_lights = 0, yield_failures = 0, missed_turns = 0, off_road = 0;
  double off_road_m = 0;  // [m] summed
  int stuck_episodes = 0, unfinished_episodes = 0;
  double interventions_per_km = 0;
  double autonomy_pct = 0;       // PilotNet's formula on the summed interventions and time
  double mean_abs_offset_m = 0;  // [m] over all steps
  double max_abs_offset_m = 0;   // [m]
  // Distance to the first intervention (drive/suites/survival.h) over the episodes that did
  // not fail: the Kaplan–Meier restricted mean up to the horizon (the longest episode length,
  // or the longest distance when lengths are unknown); episodes without an intervention are
  // censored at their distance. `unknown`: episodes left out (no distance recorded).
  double first_intervention_m = 0;          // [m]
  double first_intervention_horizon_m = 0;  // [m]
  int first_intervention_events = 0, first_intervention_unknown = 0;
};

// Aggregates `episodes` (empty gives all zeros).
AggregateScore aggregate_scores(const std::vector<ScoredEpisode>& episodes);

// The Driving Score's formula with the coefficients, in one line of text (for the pages).
std::string scoring_formula(const ScoringCoefficients& c);

}  // namespace alvinn::drive
