// SPDX-License-Identifier: Apache-2.0
#include "mobidock/sim/thruster_model.hpp"

#include "mobidock/config/range.hpp"
#include "mobidock/onboard/ds_onboard.hpp"
#include "mobidock/sim/body.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

namespace mobidock::sim {

namespace {

ThrustCurve::Branch branch(std::initializer_list<double> command, std::initializer_list<double> thrust_n) {
  ThrustCurve::Branch b;
  auto c = command.begin();
  auto f = thrust_n.begin();
  for (; c != command.end() && f != thrust_n.end() && b.points < ThrustCurve::kMaxPoints; ++c, ++f, ++b.points) {
    b.command[b.points] = *c;
    b.thrust_n[b.points] = *f;
  }
  return b;
}

Status validateBranch(const ThrustCurve::Branch& b, const char* name) {
  const std::string n = std::string("thrust curve ") + name;
  if (b.points < 2 || b.points > ThrustCurve::kMaxPoints)
    return Status::invalid(n + ": needs 2.." + std::to_string(ThrustCurve::kMaxPoints) + " points, got " +
                           std::to_string(b.points));
  for (int k = 0; k < b.points; ++k) {
    const std::string at = n + " point " + std::to_string(k);
    const double u = b.command[k], f = b.thrust_n[k];
    if (!(std::isfinite(u) && u > 0.0 && u <= 1.0))
      return Status::invalid(at + ": command must be in (0, 1], got " + formatNumber(u));
    if (!(std::isfinite(f) && f > 0.0))
      return Status::invalid(at + ": thrust must be finite and > 0 N, got " + formatNumber(f));
    if (k > 0 && !(u > b.command[k - 1])) return Status::invalid(at + ": commands must increase");
    if (k > 0 && !(f >= b.thrust_n[k - 1])) return Status::invalid(at + ": thrust must not decrease");
  }
  if (b.command[b.points - 1] != 1.0) return Status::invalid(n + ": the last point must be at full command (1)");
  return Status::ok();
}

// |F| on one branch at |u| (>= 0): zero inside the dead band, linear between the points.
double branchThrust(const ThrustCurve::Branch& b, double u) noexcept {
  if (u < b.command[0]) return 0.0;
  for (int k = 1; k < b.points; ++k) {
    if (u <= b.command[k]) {
      const double s = (u - b.command[k - 1]) / (b.command[k] - b.command[k - 1]);
      return b.thrust_n[k - 1] + s * (b.thrust_n[k] - b.thrust_n[k - 1]);
    }
  }
  return b.max();
}

// |u| for |F| (>= 0) on one branch. Below the edge's thrust F_0 nothing steady exists: the
// driver rounds to the nearer of 0 (neutral) and F_0 (the edge), so no demand is off by more
// than F_0 / 2. Then the inverse of the curve (the first command reaching F on a flat
// stretch), 1 at and beyond the maximum.
double branchCommand(const ThrustCurve::Branch& b, double f) noexcept {
  if (!(f >= 0.5 * b.thrust_n[0])) return 0.0;
  if (f < b.thrust_n[0]) return b.command[0];
  for (int k = 1; k < b.points; ++k) {
    if (f <= b.thrust_n[k]) {
      const double df = b.thrust_n[k] - b.thrust_n[k - 1];
      if (!(df > 0.0)) return b.command[k - 1];
      return b.command[k - 1] + (f - b.thrust_n[k - 1]) / df * (b.command[k] - b.command[k - 1]);
    }
  }
  return 1.0;
}

constexpr config::Range kTimeConstant = config::Range::closed(1e-6, 10.0, "s");
constexpr config::Range kRateLimit = config::Range::aboveLow(0.0, 1e12, "N/s");

}  // namespace

Status ThrustCurve::validate() const {
  if (Status s = validateBranch(forward, "forward"); !s) return s;
  return validateBranch(reverse, "reverse");
}

ThrustCurve ThrustCurve::scaled(double forward_factor, double reverse_factor) const {
  ThrustCurve c = *this;
  for (int k = 0; k < c.forward.points; ++k) c.forward.thrust_n[k] *= forward_factor;
  for (int k = 0; k < c.reverse.points; ++k) c.reverse.thrust_n[k] *= reverse_factor;
  return c;
}

// The vendor workbook's points (file comment of the header), kgf x 9.80665, to 0.1 mN. The
// dead-band edge is the first 4 us step with thrust: 1540 / 1460 us at 12 V (1536 / 1464 us
// still give zero), 1532 / 1468 us at 16 V.
ThrustCurve t200Curve(T200Supply supply) {
  ThrustCurve c;
  if (supply == T200Supply::k12V) {
    c.forward = branch({0.10, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0},
                       {0.4003, 2.4910, 5.3823, 8.7630, 12.5440, 16.7698, 21.3514, 26.6003, 31.9827, 36.4235});
    c.reverse = branch({0.10, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0},
                       {0.3559, 2.0017, 4.3148, 7.0727, 10.0085, 13.4336, 16.9922, 20.9956, 25.1324, 28.6020});
  } else {
    c.forward = branch({0.08, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0},
                       {0.4003, 0.7562, 3.9144, 8.0068, 12.5440, 17.8818, 23.8424, 30.4703, 37.4540, 45.5942, 51.4362});
    c.reverse = branch({0.08, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0},
                       {0.3559, 0.6672, 3.1582, 6.3610, 10.0085, 14.1009, 19.0384, 24.0649, 29.3582, 35.8526, 39.9079});
  }
  return c;
}

Status ThrusterModelParams::validate() const {
  if (Status s = curve.validate(); !s) return s;
  return config::requireRanges(
      {{"time_constant_s", time_constant_s, kTimeConstant}, {"rate_limit_n_per_s", rate_limit_n_per_s, kRateLimit}},
      "thruster model ");
}

ThrusterModelParams ThrusterModelParams::scaledTo(double min_thrust_n, double max_thrust_n, double time_constant_s,
                                                  T200Supply supply) {
  ThrusterModelParams p;
  const ThrustCurve vendor = t200Curve(supply);
  p.curve = vendor.scaled(max_thrust_n / vendor.forward.max(), -min_thrust_n / vendor.reverse.max());
  p.time_constant_s = time_constant_s;
  p.rate_limit_n_per_s = kPeakSlopeTimesT63 * max_thrust_n / time_constant_s;
  return p;
}

Status ThrusterModel::configure(const ThrusterModelParams& p) {
  if (Status s = p.validate(); !s) return s;
  p_ = p;
  command_ = thrust_ = 0.0;
  failed_ = false;
  configured_ = true;
  return Status::ok();
}

double ThrusterModel::staticThrust(double u) const noexcept {
  if (!(std::abs(u) <= 1.0)) u = std::isnan(u) ? 0.0 : std::copysign(1.0, u);
  if (p_.curve.forward.points < 2) return 0.0;  // an empty curve
  return u >= 0.0 ? branchThrust(p_.curve.forward, u) : -branchThrust(p_.curve.reverse, -u);
}

double ThrusterModel::commandFor(double thrust_n) const noexcept {
  if (std::isnan(thrust_n) || p_.curve.forward.points < 2) return 0.0;
  return thrust_n >= 0.0 ? branchCommand(p_.curve.forward, thrust_n) : -branchCommand(p_.curve.reverse, -thrust_n);
}

void ThrusterModel::step(double dt) noexcept {
  if (failed_ || !configured_) {
    thrust_ = 0.0;
    return;
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  const double target = staticThrust(command_);
  const double a = 1.0 - std::exp(-dt / p_.time_constant_s);
  const double max_change = p_.rate_limit_n_per_s * dt;
  thrust_ += std::clamp(a * (target - thrust_), -max_change, max_change);
}

void ThrusterModel::setFailed(bool failed) noexcept {
  if (failed == failed_) return;
  failed_ = failed;
  thrust_ = 0.0;
  command_ = 0.0;
}

void applyThrusterFailures(const std::vector<int>& numbers, SimBody& body, onboard::DsOnboardParams& ds_params) {
  ds_params.failed_thrusters.clear();
  for (const int n : numbers) {
    if (n < 1 || n > 8)
      throw std::invalid_argument("ds.failed_thrusters: " + std::to_string(n) + " is not a DS thruster (1..8)");
    body.setThrusterFailed(n - 1, true);
    ds_params.failed_thrusters.push_back(n - 1);  // DsOnboard::configure validates and tells its allocation
  }
}

}  // namespace mobidock::sim
