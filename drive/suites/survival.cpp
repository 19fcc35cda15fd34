#include "drive/suites/survival.h"

#include <algorithm>

namespace alvinn::drive {

std::vector<SurvivalObservation> survival_observations(const std::vector<EpisodeMetrics>& episodes,
                                                       int* unknown) {
  std::vector<SurvivalObservation> out;
  int missing = 0;
  for (const auto& m : episodes) {
    if (m.first_intervention_m >= 0) {
      out.push_back({m.first_intervention_m, true});
    } else if (m.interventions > 0) {
      ++missing;
    } else {
      out.push_back({m.distance_m, false});
    }
  }
  if (unknown) *unknown = missing;
  return out;
}

double SurvivalCurve::survival_at(double d) const {
  double s = 1;
  for (std::size_t k = 0; k < distance_m.size() && distance_m[k] <= d; ++k) s = survival[k];
  return s;
}

SurvivalCurve kaplan_meier(std::vector<SurvivalObservation> obs, double horizon_m) {
  SurvivalCurve c;
  c.episodes = static_cast<int>(obs.size());
  c.distance_m = {0.0};
  c.survival = {1.0};
  // Events first at equal distances: the censored ones were still at risk there.
  std::sort(obs.begin(), obs.end(), [](const SurvivalObservation& a, const SurvivalObservation& b) {
    if (a.distance_m != b.distance_m) return a.distance_m < b.distance_m;
    return a.event && !b.event;
  });
  double tau = horizon_m;
  if (!(tau > 0)) {
    tau = 0;
    for (const auto& o : obs) tau = std::max(tau, o.distance_m);
  }
  c.horizon_m = tau;
  if (obs.empty()) return c;

  double s = 1;
  std::size_t i = 0;
  const std::size_t n = obs.size();
  while (i < n) {
    const double d = obs[i].distance_m;
    std::size_t events = 0, j = i;
    for (; j < n && obs[j].distance_m == d; ++j) events += obs[j].event ? 1 : 0;
    if (events > 0) {
      const double at_risk = static_cast<double>(n - i);
      s *= 1.0 - static_cast<double>(events) / at_risk;
      c.distance_m.push_back(d);
      c.survival.push_back(s);
      c.events += static_cast<int>(events);
      if (c.median_m < 0 && s <= 0.5) c.median_m = d;
    }
    i = j;
  }
  // ∫0^τ S: the steps up to τ.
  double area = 0;
  for (std::size_t k = 0; k < c.distance_m.size(); ++k) {
    const double from = c.distance_m[k];
    const double to = k + 1 < c.distance_m.size() ? c.distance_m[k + 1] : tau;
    if (from >= tau) break;
    area += c.survival[k] * (std::min(to, tau) - from);
  }
  c.restricted_mean_m = area;
  double sum = 0;
  for (const auto& o : obs) sum += std::min(o.distance_m, tau);
  c.plain_mean_m = sum / static_cast<double>(n);
  return c;
}

}  // namespace alvinn::drive
