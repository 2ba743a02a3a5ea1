#include "lpv_tracker/sim/run_phases.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lpv_tracker/reference_trajectory.hpp"
#include "lpv_tracker/sim/terrain.hpp"

namespace lpv_tracker {
namespace sim {

const char* to_string(RunPhase phase) noexcept {
  switch (phase) {
    case RunPhase::startup: return "startup";
    case RunPhase::slope: return "slope";
    case RunPhase::crease: return "crease";
    case RunPhase::speed_change: return "speed_change";
    case RunPhase::flat_turn: return "flat_turn";
    case RunPhase::flat_straight: return "flat_straight";
    case RunPhase::push: return "push";
    case RunPhase::stop: return "stop";
    case RunPhase::after_stop: return "after_stop";
  }
  return "?";
}

const std::array<RunPhase, kRunPhaseCount>& all_run_phases() noexcept {
  static const std::array<RunPhase, kRunPhaseCount> all{
      RunPhase::startup,       RunPhase::slope, RunPhase::crease,
      RunPhase::speed_change,  RunPhase::flat_turn, RunPhase::flat_straight,
      RunPhase::push,          RunPhase::stop,  RunPhase::after_stop};
  return all;
}

void PhaseOptions::validate() const {
  const auto check = [](double v, bool positive, const char* field) {
    if (!std::isfinite(v) || v < 0.0 || (positive && v == 0.0))
      throw std::invalid_argument(std::string("PhaseOptions.") + field + ": must be finite and " +
                                  (positive ? "> 0" : ">= 0"));
  };
  check(startup_settle, false, "startup_settle");
  check(stop_settle, false, "stop_settle");
  check(push_settle, false, "push_settle");
  check(crease_distance, false, "crease_distance");
  check(slope_threshold, false, "slope_threshold");
  check(crease_min_change, true, "crease_min_change");
  check(path_step, true, "path_step");
  check(time_step, true, "time_step");
}

RunPhase PhaseSchedule::at(double t) const noexcept {
  if (intervals.empty()) return RunPhase::after_stop;
  auto it = std::upper_bound(intervals.begin(), intervals.end(), t + 1e-9,
                             [](double tt, const PhaseInterval& i) { return tt < i.t0; });
  return (it == intervals.begin() ? it : it - 1)->phase;
}

double PhaseSchedule::time_in(RunPhase phase) const noexcept {
  double sum = 0;
  for (const PhaseInterval& i : intervals)
    if (i.phase == phase) sum += i.t1 - i.t0;
  return sum;
}

namespace {

/// Arc lengths [m] along the reference path where the inclination met by the path changes by
/// at least min_change between two samples path_step apart (the creases of the terrain).
std::vector<double> crease_positions(const ReferenceTrajectory<double>& ref, const TerrainMap& map,
                                     const PhaseOptions& o) {
  std::vector<double> out;
  const auto slope_at = [&](double s) {
    const ReferenceSample<double> r = ref.at_arc_length(s, 0.0);
    return map.surface_at(r.x, r.y).slope_along(r.psi);
  };
  const std::size_t n = std::size_t(std::ceil(ref.length() / o.path_step));
  double prev = slope_at(0.0);
  for (std::size_t i = 1; i <= n; ++i) {
    const double s = std::min(double(i) * o.path_step, ref.length());
    const double cur = slope_at(s);
    if (std::abs(cur - prev) >= o.crease_min_change) {
      const double mid = s - o.path_step / 2;
      // A change spread over neighbouring samples is one crease.
      if (out.empty() || mid - out.back() > 1.5 * o.path_step) out.push_back(mid);
    }
    prev = cur;
  }
  return out;
}

}  // namespace

PhaseSchedule run_phases(const io::Scenario& scenario, const PhaseOptions& o) {
  o.validate();
  const ReferenceTrajectory<double> ref(scenario.reference);
  const TerrainMap map(scenario.terrain);
  PhaseSchedule sched;
  sched.reference_end = ref.duration();
  sched.crease_arc_lengths = crease_positions(ref, map, o);
  const double ramp = scenario.reference.start_stop_time;

  const auto classify = [&](double t) {
    for (const Disturbance& d : scenario.disturbances) {
      const double end = d.time + (d.kind == Disturbance::Kind::force ? d.duration : 0.0);
      if (t >= d.time && t < end + o.push_settle) return RunPhase::push;
    }
    if (t < ramp + o.startup_settle) return RunPhase::startup;
    if (t >= sched.reference_end + o.stop_settle) return RunPhase::after_stop;
    if (t >= sched.reference_end - ramp) return RunPhase::stop;
    const ReferenceSample<double> r = ref.evaluate(t);
    for (double c : sched.crease_arc_lengths)
      if (std::abs(r.s - c) <= o.crease_distance) return RunPhase::crease;
    const Segment<double>& seg = scenario.reference.segments[r.segment];
    if (std::abs(r.v_r0 - seg.v_r0) > 1e-9) return RunPhase::speed_change;
    const double slope = map.surface_at(r.x, r.y).slope_along(r.psi);
    if (std::abs(slope) > o.slope_threshold) return RunPhase::slope;
    return seg.kind == SegmentKind::arc ? RunPhase::flat_turn : RunPhase::flat_straight;
  };

  const std::size_t n = std::size_t(std::ceil(scenario.duration / o.time_step - 1e-9));
  for (std::size_t k = 0; k < n; ++k) {
    const double t0 = double(k) * o.time_step;
    const double t1 = std::min(double(k + 1) * o.time_step, scenario.duration);
    const RunPhase p = classify(t0);
    if (!sched.intervals.empty() && sched.intervals.back().phase == p)
      sched.intervals.back().t1 = t1;
    else
      sched.intervals.push_back({t0, t1, p});
  }
  return sched;
}

}  // namespace sim
}  // namespace lpv_tracker
