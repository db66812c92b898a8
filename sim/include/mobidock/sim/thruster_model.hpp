// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file One thruster as it behaves in the water: a measured static thrust curve against the
/// ESC command (asymmetric forward and reverse, a dead band around neutral), then a rate limit
/// and a first-order lag on the thrust (docs/vehicles.md, "Thrusters").
///
/// Command: u = (PWM - 1500 us) / 400 us in [-1, 1], the Blue Robotics Basic ESC's range
/// (1100-1900 us, neutral 1500 us). Positive u is the thruster's forward direction (water
/// expelled aft, cable side first), which is +x of its URDF link.
///
/// The chain per physics step:
///   demand [N] --driver--> u = curve^-1(demand) --ESC/propeller--> F_ss = curve(u)
///   F += clamp((1 - exp(-dt / tau)) (F_ss - F), -R dt, R dt)
/// The driver is the DS's own thruster driver: it inverts the same vendor table, so demand and
/// thrust differ by what the hardware cannot do: no steady thrust inside the dead band (a
/// demand below the thrust F_0 at its edge is rounded to the nearer of 0 and F_0, the usual
/// dead-band compensation), the asymmetric limits, the rate limit and the lag. A failed
/// thruster gives exactly zero whatever it is told.
///
/// Curves: Blue Robotics, "T200 Public Performance Data 10-20V (September 2019)" (bollard
/// thrust of one T200 with a Basic ESC R3, 4 us steps, 1100-1900 us; values below 300 RPM
/// reported as zero), as transcribed by a public profile of it (docs/vehicles.md names it; the
/// workbook itself was not opened). The 12 V and 16 V sheets' points at every 0.1 of the
/// command and at the dead-band edge are in thruster_model.cpp; their full-throttle values
/// agree with the product page's figures as others quote them (3.71 / 2.92 kgf forward /
/// reverse at 12 V, 5.25 kgf forward at 16 V).
///
/// Rate limit: von Benzon et al. (2022, J. Mar. Sci. Eng. 10(12):1898) identify the T200's
/// thrust response as K(s) = (6136 s + 108700) / (s^3 + 89 s^2 + 9258 s + 108700). Its unit
/// step reaches 1 - 1/e at t63 = 19.97 ms and rises at most at 41.63 /s (at 14.3 ms), i.e.
/// 0.8315 / t63: a first-order lag's initial slope 1/tau overstates that by 1.2. The model
/// keeps the lag and caps the slope at kPeakSlopeTimesT63 x F_max / tau, the measured peak
/// in the lag's own time units, so it scales with the vehicle as the lag does.

#include "mobidock/status.hpp"

#include <array>
#include <vector>

namespace mobidock::onboard {
struct DsOnboardParams;
}

namespace mobidock::sim {

class SimBody;

/// Static bollard thrust against the command, one branch per direction: |F| at |u| for
/// command[0] < ... < command[points - 1] = 1, command[0] the dead-band edge (the first
/// command with steady thrust, thrust[0] > 0); |u| < command[0] gives zero, linear
/// interpolation between the points.
struct ThrustCurve {
  static constexpr int kMaxPoints = 16;
  struct Branch {
    std::array<double, kMaxPoints> command{};   ///< |u| [-], increasing, last = 1
    std::array<double, kMaxPoints> thrust_n{};  ///< |F| [N], positive, non-decreasing
    int points = 0;
    double max() const { return points > 0 ? thrust_n[points - 1] : 0.0; }
    double deadBand() const { return points > 0 ? command[0] : 0.0; }
  };
  Branch forward;  ///< u > 0
  Branch reverse;  ///< u < 0 (magnitudes)

  /// Each branch: 2..kMaxPoints points, commands increasing in (0, 1] ending at 1, thrusts
  /// finite, positive and non-decreasing. The message names the branch and point.
  Status validate() const;
  /// Both branches' thrust times `forward_factor` and `reverse_factor`.
  ThrustCurve scaled(double forward_factor, double reverse_factor) const;
};

enum class T200Supply { k12V, k16V };

/// The vendor's T200 curve at that supply voltage (file comment), in newtons
/// (kgf x 9.80665).
ThrustCurve t200Curve(T200Supply supply);

/// The peak slope of the T200's identified unit step response times its 63 % rise time
/// (file comment): the rate limit is this x F_max / tau.
inline constexpr double kPeakSlopeTimesT63 = 0.8315;

struct ThrusterModelParams {
  ThrustCurve curve = t200Curve(T200Supply::k12V);  ///< [N] at the installed size
  double time_constant_s = 0.05;                    ///< [s] first-order lag of the thrust
  double rate_limit_n_per_s = 0.0;                  ///< [N/s] fastest thrust change, > 0

  /// curve.validate(); time_constant_s in [1e-6, 10] s; rate_limit_n_per_s in (0, 1e12] N/s.
  Status validate() const;

  /// The vendor curve (`supply`) scaled per branch to the limits [min_thrust_n, max_thrust_n]
  /// a vehicle file states (max > 0 > min), the lag `time_constant_s`, and the rate limit
  /// kPeakSlopeTimesT63 x max_thrust_n / time_constant_s. A file whose limits are the vendor's
  /// times lambda^3 (Froude scaling) gets one factor on both branches.
  static ThrusterModelParams scaledTo(double min_thrust_n, double max_thrust_n, double time_constant_s,
                                      T200Supply supply = T200Supply::k12V);
};

class ThrusterModel {
 public:
  /// Validates and takes `p`; the state restarts at zero thrust, working. Set-up.
  Status configure(const ThrusterModelParams& p);

  /// Static thrust [N] at command u (clamped to [-1, 1]; NaN gives 0). Real-time safe.
  double staticThrust(double u) const noexcept;
  /// The driver's command for a demanded thrust [N]: the inverse of the curve on its
  /// non-zero part; below the edge's thrust F_0, the edge for |demand| >= F_0 / 2 and 0
  /// (neutral) under it; +-1 beyond the limits, 0 for NaN. Real-time safe.
  double commandFor(double thrust_n) const noexcept;

  /// Demands a thrust [N] (through commandFor). Real-time safe.
  void demand(double thrust_n) noexcept { command_ = commandFor(thrust_n); }
  /// Advances the thrust by dt [s] (nothing for dt <= 0 or NaN; zero thrust before a
  /// successful configure()). Real-time safe.
  void step(double dt) noexcept;

  /// A failed thruster gives exactly zero from now on, whatever it is told; working again, it
  /// restarts from zero thrust and a neutral command (until the next demand). Real-time safe.
  void setFailed(bool failed) noexcept;
  bool failed() const { return failed_; }

  double thrust() const { return thrust_; }    ///< [N] actual, lagged
  double command() const { return command_; }  ///< [-] last command u
  const ThrusterModelParams& params() const { return p_; }

 private:
  ThrusterModelParams p_;
  double command_ = 0.0;
  double thrust_ = 0.0;
  bool failed_ = false;
  bool configured_ = false;
};

/// Applies a scenario's `ds.failed_thrusters` (thruster numbers 1..8, as thruster_N in the DS
/// URDF): each gives zero thrust in `body`, and the DS's onboard software is told (its
/// `failed_thrusters`, 0-based indices, replaced), as the DS's fault detection would report
/// it. @throws std::invalid_argument for a number out of range.
void applyThrusterFailures(const std::vector<int>& numbers, SimBody& body, onboard::DsOnboardParams& ds_params);

}  // namespace mobidock::sim
