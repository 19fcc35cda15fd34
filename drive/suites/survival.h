#pragma once
// Distance to the first intervention, with right-censoring: a Kaplan–Meier estimate of the
// share of episodes still without an intervention after d metres, its restricted mean up to
// a horizon (the mean distance to the first intervention when no episode could go further),
// and the plain mean with the censored episodes at their full distance (a lower bound).
// docs/SCORING.md ("Distance to the first intervention") defines every number.

#include <vector>

#include "drive/episodes/monitor.h"

namespace alvinn::drive {

// One episode: the distance of its first intervention (event), or the distance it drove
// without any (censored: it ended first).
struct SurvivalObservation {
  double distance_m = 0;  // [m]
  bool event = false;     // true: an intervention at distance_m
};

// The observations of `episodes`' metrics: an event at first_intervention_m, else censored at
// distance_m. Episodes with interventions but no first_intervention_m (files written before
// the field) are not known: left out and counted in `unknown`.
std::vector<SurvivalObservation> survival_observations(const std::vector<EpisodeMetrics>& episodes,
                                                       int* unknown = nullptr);

struct SurvivalCurve {
  int episodes = 0;  // observations used
  int events = 0;    // of them with an intervention
  int unknown = 0;   // episodes left out (no first-intervention distance recorded)
  // The step function: S(d) = survival[k] for distance_m[k] <= d < distance_m[k+1]; the first
  // point is (0, 1), one more point per distance with an event.
  std::vector<double> distance_m, survival;
  double horizon_m = 0;          // [m] τ of the restricted mean
  double restricted_mean_m = 0;  // [m] ∫0^τ S(d) dd (τ when no episode had an intervention)
  double median_m = -1;          // [m] smallest d with S(d) <= 0.5; -1 when not reached
  double plain_mean_m = 0;       // [m] mean of min(distance, τ), censored ones at theirs
  double survival_at(double d) const;
};

// Kaplan–Meier over `obs` (any order; at equal distances events come before censorings, as
// usual). `horizon_m` <= 0 takes the largest distance observed. Empty input gives episodes 0,
// the point (0, 1) and means 0.
SurvivalCurve kaplan_meier(std::vector<SurvivalObservation> obs, double horizon_m);

}  // namespace alvinn::drive
