// Timing of the IMU samples fed to the pitch estimators, and IMU dropouts: one rule for
// sim::ClosedLoop, the ROS controller node and users' own loops.
// Each sample's spacing dt goes to the estimators (eqs. (21)-(25) with Ts = dt). A spacing longer
// than gap_timeout is a dropout: the returning sample's rate covers one IMU period only
// (dt_rate; integrating it over the whole gap would invent a rotation), and the rest of the
// spacing (gap) passed unmeasured, for KalmanPitchFilter::coast(). Time going backwards is
// passed on as dt < 0, which resets the estimators (pitch_estimator.hpp).
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "lpv_tracker/types.hpp"

namespace lpv_tracker {

template <typename Scalar = double>
struct ImuSampleTimingConfig {
  Scalar gap_timeout = Scalar(0.05);     ///< a spacing longer than this is a dropout [s]
  Scalar nominal_period = Scalar(0.01);  ///< IMU period until a regular spacing is seen [s]

  void validate() const {
    auto need = [](bool ok, const char* field, const char* why) {
      if (!ok)
        throw std::invalid_argument(std::string("ImuSampleTimingConfig.") + field + ": " + why);
    };
    need(is_finite(gap_timeout) && gap_timeout > Scalar(0), "gap_timeout",
         "must be finite and > 0 [s]");
    need(is_finite(nominal_period) && nominal_period > Scalar(0) && nominal_period <= gap_timeout,
         "nominal_period", "must be finite, > 0 and <= gap_timeout [s]");
  }
};

/// How the estimators use one sample. NaN dt for a non-finite stamp (the estimators reject it).
template <typename Scalar = double>
struct ImuSampleInterval {
  Scalar dt = Scalar(0);       ///< since the previous sample [s]; 0 for the first one
  Scalar dt_rate = Scalar(0);  ///< time the sample's rate covers [s]: dt, or one period
  Scalar gap = Scalar(0);      ///< unmeasured time before it [s]: dt - dt_rate, 0 if no dropout
};

template <typename Scalar = double>
class ImuSampleTiming {
 public:
  explicit ImuSampleTiming(const ImuSampleTimingConfig<Scalar>& cfg = {}) : cfg_(cfg) {
    cfg_.validate();
    reset();
  }

  /// The interval of a sample stamped t [s]. A non-finite t leaves the timing unchanged.
  ImuSampleInterval<Scalar> next(const Scalar& t) noexcept {
    ImuSampleInterval<Scalar> s;
    if (!is_finite(t)) {
      s.dt = s.dt_rate = std::numeric_limits<Scalar>::quiet_NaN();
      return s;
    }
    if (have_last_) s.dt = t - last_;
    s.dt_rate = s.dt;
    if (s.dt > cfg_.gap_timeout) {
      ++gaps_;
      s.dt_rate = period_;
      s.gap = s.dt - period_;
    } else if (s.dt > Scalar(0)) {
      period_ = s.dt;  // the sensor's period, from the last regular spacing
    } else if (s.dt < Scalar(0)) {
      ++backwards_;  // time went backwards: the estimators reset on this sample
    }
    last_ = t;
    have_last_ = true;
    return s;
  }

  /// Forgets the previous sample (the next one is a first one); keeps the gap count.
  void reset() noexcept {
    have_last_ = false;
    last_ = Scalar(0);
    period_ = cfg_.nominal_period;
  }

  std::uint64_t gaps() const noexcept { return gaps_; }      ///< dropouts met so far
  /// Samples stamped before the previous one (dt < 0: the estimators reset), so far.
  std::uint64_t backwards() const noexcept { return backwards_; }
  const Scalar& period() const noexcept { return period_; }  ///< current IMU period [s]
  const ImuSampleTimingConfig<Scalar>& config() const noexcept { return cfg_; }

 private:
  ImuSampleTimingConfig<Scalar> cfg_;
  Scalar last_ = Scalar(0);
  Scalar period_ = Scalar(0);
  bool have_last_ = false;
  std::uint64_t gaps_ = 0;
  std::uint64_t backwards_ = 0;
};

}  // namespace lpv_tracker
