// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "mobidock/config/range.hpp"
#include "mobidock/geo/frames.hpp"
#include "mobidock/status.hpp"

#include <cmath>
#include <string>

namespace mobidock::sim {

/// Ocean current in the local ENU frame, uniform in space: a constant part plus an optional
/// sinusoidal variation in time, v(t) = mean + amplitude sin(2 pi t / period). Irrotational.
struct CurrentField {
  geo::Vec3 mean = geo::Vec3::Zero();       ///< [m/s] east, north, up
  geo::Vec3 amplitude = geo::Vec3::Zero();  ///< [m/s]
  double period_s = 600.0;

  Status validate() const {
    if (!mean.allFinite() || !amplitude.allFinite()) return Status::invalid("current: velocities must be finite");
    if ((mean.cwiseAbs() + amplitude.cwiseAbs()).maxCoeff() > 5.0) return Status::invalid("current: speeds over 5 m/s are not ocean currents");
    if (!(period_s > 0.0 && std::isfinite(period_s))) return Status::invalid("current.period_s must be > 0, got " + config::formatNumber(period_s));
    return Status::ok();
  }
  geo::Vec3 velocity(double t) const noexcept { return mean + amplitude * std::sin(2.0 * geo::kPi * t / period_s); }
  geo::Vec3 acceleration(double t) const noexcept {
    const double w = 2.0 * geo::kPi / period_s;
    return amplitude * (w * std::cos(w * t));
  }
};

}  // namespace mobidock::sim
