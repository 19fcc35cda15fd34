#include "drive/drivers/speed_planner.h"

#include <algorithm>
#include <cmath>

namespace alvinn::drive {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kInsideTauS = 0.5;    // [s] speed correction time for a limit already reached
constexpr double kHorizonExtraM = 30;  // [m] looked ahead beyond the braking distance
constexpr int kMaxCrossings = 4;       // junctions ahead considered per step
constexpr double kQueueMps = 2.0;      // [m/s] a leader slower than this may not move on soon
constexpr double kClearGapM = 2.0;     // [m] room wanted behind it beyond the junction
constexpr double kStoodMps = 0.05;     // [m/s] slower than this the car has stopped
constexpr double kStoodAtLineM = 1.5;  // [m] ... at a stop sign when this close to its point

// [s] time to drive `distance` from speed v accelerating at `accel` (v > 0 or accel > 0).
double time_to_cover(double distance, double v, double accel) {
  if (distance <= 0) return 0;
  if (accel <= 0) return distance / std::max(v, 0.1);
  return (std::sqrt(v * v + 2 * accel * distance) - v) / accel;
}

// [m/s^2] the hardest braking for an amber light the car could not clear in time.
constexpr double kAmberHardDecelMps2 = 4.5;

// [s] a cautious estimate of the time the car takes from `v` [m/s], its front `d` [m] before
// where it would stop, until its rear is out of crossing `c`: at its speed now or the speed
// of the junction's sharpest curve, whichever is lower (no speeding up counted).
double amber_clear_s(const PlanInput& in, const RouteCrossing& c, double d, double v,
                     double a_lat) {
  const double cross_m = std::max(0.0, d) + (c.s_exit_m - c.s_stop_m) + in.length_m;
  double v_pass = v;
  if (in.curvature && !in.curvature->empty()) {
    for (double x = c.s_stop_m; x <= c.s_exit_m; x += 1.0) {
      const double k = std::abs(in.curvature->at(x));
      if (k > 1e-4) v_pass = std::min(v_pass, std::sqrt(a_lat / k));
    }
  }
  return cross_m / std::max(v_pass, 1.0);
}

}  // namespace

const char* plan_reason_name(PlanReason r) {
  switch (r) {
    case PlanReason::kCruise: return "cruise";
    case PlanReason::kSpeedLimit: return "speed_limit";
    case PlanReason::kCurve: return "curve";
    case PlanReason::kRedLight: return "red_light";
    case PlanReason::kYield: return "yield";
    case PlanReason::kKeepClear: return "keep_clear";
    case PlanReason::kLaneChange: return "lane_change";
    case PlanReason::kStopSign: return "stop_sign";
  }
  return "?";
}

double curve_speed_mps(double kappa, double a_lat) {
  const double k = std::abs(kappa);
  return k > 1e-9 ? std::sqrt(a_lat / k) : kInf;
}

double braking_envelope_mps(double limit, double distance, double decel) {
  return std::sqrt(limit * limit + 2 * decel * std::max(0.0, distance));
}

double accel_for_limit(double v, double limit, double distance, double decel, double dt) {
  if (limit == kInf) return kInf;
  // Already there (the car is in the curve or on the slower lane): correct within a moment.
  if (distance <= 0) return (limit - v) / kInsideTauS;
  // Braking needed to meet the limit exactly at the distance; harder than comfortable only
  // when the limit came into view too late (a light turning amber nearby).
  const double need = (v * v - limit * limit) / (2 * distance);
  if (need > decel) return -need;
  // On or below the comfortable braking curve: the speed that is on it after this step.
  const double next = braking_envelope_mps(limit, distance - v * dt, decel);
  return (next - v) / dt;
}

SpeedPlan SpeedPlanner::plan(const PlanInput& in) {
  SpeedPlan out;
  const PlannerParams& p = params_;
  const double v = in.speed_mps, s = in.s_centre_m, s_front = s + in.front_ahead_m;
  const double b = p.comfort_decel_mps2;
  out.cruise_mps = in.target_speed_mps;
  if (in.lanes && p.lane_speed_limits) {
    const double here = in.lanes->speed_limit_at(s);
    if (here < out.cruise_mps) {
      out.cruise_mps = here;
      out.reason = PlanReason::kSpeedLimit;
    }
  }
  const double v_top = std::max(v, out.cruise_mps);
  const double horizon = v_top * v_top / (2 * b) + kHorizonExtraM;
  auto consider = [&](double limit, double distance, PlanReason why) {
    const double a = accel_for_limit(v, limit, distance, b, in.dt_s);
    if (a < out.accel_limit_mps2) {
      out.accel_limit_mps2 = a;
      out.reason = why;
    }
  };

  // Curves and junction turns: the car's centre must be at the curve speed at each point.
  // The samples sit on a fixed 1 m grid of arc length (not one that moves with the car, which
  // would make the binding point jump), and each holds over its whole window, x +- h: the
  // car is at the curve speed from where the turn begins to where it ends.
  if (in.curvature && !in.curvature->empty()) {
    const double h = in.curvature->half_window_m();
    for (double x = std::floor(s - h); x <= s + horizon + h; x += 1.0) {
      const double k = in.curvature->at(x);
      if (k > 1e-4) {
        consider(curve_speed_mps(k, p.lateral_accel_mps2), x - h - s, PlanReason::kCurve);
      }
    }
  }
  // Lower speed limits ahead hold from where the front bumper reaches them.
  if (in.lanes && p.lane_speed_limits) {
    in.lanes->limit_changes(s, s_front + horizon, changes_);
    for (const auto& c : changes_) {
      if (c.speed_mps < v_top) consider(c.speed_mps, c.s_m - s_front, PlanReason::kSpeedLimit);
    }
  }

  // Junctions: stop lines of red and amber lights, and of links that must give way to a
  // foe with priority that is near.
  if (in.lanes && in.junctions) {
    const auto& crossings = in.lanes->crossings();
    const std::size_t first = in.lanes->next_crossing(s_front);
    if (committed_ != kNone && committed_ < first) committed_ = kNone;  // passed it
    if (stopped_at_ != kNone && stopped_at_ < first) stopped_at_ = kNone;
    for (std::size_t i = first; i < crossings.size() && i < first + kMaxCrossings; ++i) {
      const RouteCrossing& c = crossings[i];
      if (c.s_stop_m - s_front > horizon) break;
      const double d = c.s_stop_m - p.stop_margin_m - s_front;  // [m] to where the front stops
      const double need = v * v / (2 * std::max(d, 0.01));      // [m/s^2] to stop there
      LinkStatus st = in.junctions->status(c, false);
      bool stop = false;
      PlanReason why = PlanReason::kRedLight;
      if (committed_ == i) {
        // Driving through on amber: nothing more to decide here.
      } else if (is_stop_signal(st.state)) {
        // Amber: stop when that is comfortable, else go on. Red: stop whenever the car can.
        const double allowed = st.state == 'y' ? p.stop_decel_mps2 : in.max_decel_mps2;
        if (need <= allowed) {
          stop = true;
        } else if (st.state == 'y' && need <= std::min(kAmberHardDecelMps2, in.max_decel_mps2) &&
                   amber_clear_s(in, c, d, v, p.lateral_accel_mps2) > st.switch_in_s) {
          // Amber, too near to stop comfortably, but too slow to be across before red (a
          // turn taken slowly): brake harder. Without internal lanes SUMO's cross traffic
          // jumps across the junction at its green, into a car still in it.
          stop = true;
        } else {
          committed_ = i;
        }
      } else if (is_stop_sign(st.state) && stopped_at_ != i &&
                 need <= in.max_decel_mps2) {
        // A stop sign: a full stop at the line first (giving way comes after it).
        if (v < kStoodMps && d < kStoodAtLineM) {
          stopped_at_ = i;
        } else {
          stop = true;
          why = PlanReason::kStopSign;
        }
      }
      // Give way unless the ego is across before the foe arrives, with a gap.
      const double cross_m =
          std::max(0.0, d + p.stop_margin_m) + (c.s_exit_m - c.s_stop_m) + in.length_m;
      const double t_clear = time_to_cover(cross_m, v, in.max_accel_mps2);
      if (!stop && committed_ != i && must_yield(st.state) && need <= in.max_decel_mps2) {
        st = in.junctions->status(c, true);
        // A foe counts as due as soon as it could be if it sped up now (a car creeping to its
        // line, or waiting there, is away before its speed says).
        if (st.foe_in_junction || std::min(st.foe_arrival_s, st.foe_arrival_accel_s) <
                                      t_clear + p.yield_gap_s) {
          stop = true;
          why = PlanReason::kYield;
        }
      }
      // A turn sweeps across the lanes beside the ego on its inside: a car coming up on one
      // of them (SUMO's cars keep their speed through a junction without internal lanes)
      // goes first, as a careful driver lets it, whatever the right of way says.
      if (!stop && committed_ != i && std::abs(c.turn_rad) > kSideTurnRad &&
          d > -p.stop_margin_m && need <= in.max_decel_mps2) {
        const LinkStatus side = in.junctions->status(c, true);
        if (side.side_arrival_s < t_clear + p.yield_gap_s) {
          stop = true;
          why = PlanReason::kYield;
        }
      }
      // Keep the junction clear: a slow vehicle just beyond it leaves no room for the ego,
      // which would otherwise stop across the junction behind it (and block the crossing
      // traffic, or be hit by it). Waiting at the line needs the front not past it yet.
      if (!stop && d > -p.stop_margin_m && need <= in.max_decel_mps2 &&
          in.leader_speed_mps < kQueueMps && in.leader_rear_s_m > c.s_stop_m &&
          in.leader_rear_s_m < c.s_exit_m + in.length_m + kClearGapM) {
        stop = true;
        why = PlanReason::kKeepClear;
      }
      if (stop) {
        consider(0.0, d, why);
        out.stopping = true;
        break;  // nothing beyond a stop line matters this step
      }
    }
  }
  // A lane change without a safe gap: wait before it while the car can still stop there
  // (whatever the junction beyond it says: the nearer stop binds).
  if (in.lane_change_gate_s_m > s_front) {
    const double d = in.lane_change_gate_s_m - p.stop_margin_m - s_front;
    if (v * v / (2 * std::max(d, 0.01)) <= in.max_decel_mps2) {
      consider(0.0, d, PlanReason::kLaneChange);
      out.stopping = true;
    }
  }
  out.accel_limit_mps2 = std::max(out.accel_limit_mps2, -in.max_decel_mps2);
  return out;
}

}  // namespace alvinn::drive
