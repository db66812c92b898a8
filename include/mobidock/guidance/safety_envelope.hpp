// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Safety envelope: limits the DS's speed towards and relative to the TAUV as a function
/// of the distance, whatever law produced the command (applied after the blend).
///
/// Geometry: the *docking point* q is where the DS centre of gravity sits when the two docking
/// interfaces coincide (the last waypoint, moving with the TAUV). With the DS aligned to the
/// TAUV, q - p_ds is exactly the vector between the two interfaces, so the envelope measures
/// the distance the docking criterion measures. The line between the two centres of gravity
/// would be the wrong line: at the docked pose it is still 0.6 m long and points into the
/// TAUV hull, so a profile on it would either forbid docking or allow ramming.
///
///   r = q - p_ds,  d = |r|,  u = r / d,  w = v_ds - v_q (relative velocity, DS to q)
///   closing speed   c = w . u            limited to  c <= Vc(d)
///   relative speed  s = |w|              limited to  s <= Vr(d)
///   profile         V(d) = clamp(v_min + slope (d - start), v_min, v_max)   (a cone of approach)
///
/// Acceleration level. The guidance outputs the DS acceleration a; with a_rel = a - a_q,
/// dc/dt = u . a_rel - |w_perp|^2 / d <= u . a_rel and ds/dt = (w/|w|) . a_rel. The envelope
/// asks, for h = V(d) - speed >= 0, the control-barrier condition dh/dt >= -h / tau, which with
/// dV/dt = V'(d) dd/dt = -V'(d) c (dropping the centripetal term, which only helps) is
///
///   u . a_rel     <= (Vc(d) - c) / tau - Vc'(d) c
///   w/|w| . a_rel <= (Vr(d) - s) / tau - Vr'(d) c
///
/// A speed inside its limit may still grow towards it at (V - speed)/tau; a speed beyond it is
/// brought back with time constant tau. The command is replaced by its Euclidean projection on
/// these (at most two) half-spaces: changed only as much as needed, untouched when both hold
/// (receding, or slow enough). If the projected command exceeds max_acc, the part across the
/// active constraint normals is shortened first; only if braking alone needs more than max_acc
/// is the braking itself clipped (status kSaturated: the envelope cannot be met this step).
///
/// Consistency with docking: the limits are on the *relative* motion, so matching the TAUV's
/// velocity (w = 0) is always inside them, and V(0) = v_min > 0 lets the DS close the last
/// centimetres (validate() demands v_min >= 0.05 m/s, the docking criterion's default relative
/// speed `success.max_rel_speed_mps`, so every speed the criterion accepts is allowed).
///
/// Real-time safe: applySafetyEnvelope is noexcept, allocates nothing, no loop.

#include "mobidock/guidance/types.hpp"
#include "mobidock/status.hpp"

#include <cstdint>

namespace mobidock::guidance {

/// V(d) = clamp(v_min + slope (d - start), v_min, v_max).
struct SpeedProfile {
  double min_mps = 0.1;       ///< v_min [m/s], allowed at d <= start_m
  double max_mps = 1.0;       ///< v_max [m/s], the far-field cap
  double slope_per_s = 0.2;   ///< [1/s] growth with distance; also the deceleration per unit speed to follow it
  double start_m = 0.25;      ///< [m] distance up to which v_min applies

  double limit(double d_m) const noexcept;
  /// dV/dd at d [1/s]: slope inside the ramp, 0 on the flat parts.
  double derivative(double d_m) const noexcept;
  Status validate(const char* name) const;
};

struct SafetyEnvelopeParams {
  bool enabled = true;
  /// Closing speed towards the docking point: 0.10 m/s within 0.25 m, +0.2 m/s per metre.
  SpeedProfile closing{0.10, 1.0, 0.2, 0.25};
  /// Relative speed of the DS to the docking point: 0.15 m/s within 1 m (about where the DS
  /// hull, 1.29 x 1.63 m, can touch the TAUV), +0.2 m/s per metre, 1.5 m/s far away.
  SpeedProfile relative{0.15, 1.5, 0.2, 1.0};
  double time_constant_s = 1.0;  ///< tau [s], how fast a speed beyond its limit is brought back

  Status validate() const;
};

/// What the envelope did in one step. Ordered by severity.
enum class EnvelopeStatus : std::uint8_t {
  kInactive = 0,  ///< the command satisfied both limits (or the envelope is disabled)
  kLimited,       ///< the command was projected onto the limits
  kSaturated,     ///< braking to the limits needs more than max_acc: braking clipped to max_acc
};
const char* toString(EnvelopeStatus s);

struct EnvelopeResult {
  Vec3 linear_acc = Vec3::Zero();  ///< [m/s^2] the command to apply
  EnvelopeStatus status = EnvelopeStatus::kInactive;
  double distance_m = 0.0;         ///< d
  double closing_speed_mps = 0.0;  ///< c
  double closing_limit_mps = 0.0;  ///< Vc(d)
  double relative_speed_mps = 0.0; ///< s
  double relative_limit_mps = 0.0; ///< Vr(d)
};

/// Running counts, for logs and the trial summary.
struct EnvelopeCounters {
  std::uint64_t steps = 0;      ///< steps the envelope was evaluated
  std::uint64_t limited = 0;    ///< steps with status kLimited
  std::uint64_t saturated = 0;  ///< steps with status kSaturated
  double max_correction_mps2 = 0.0;  ///< largest |a_out - a_in|
};

/// Applies the envelope to the DS acceleration command.
/// @param a_cmd  DS CG acceleration command [m/s^2], local frame
/// @param r_m    q - p_ds [m], DS CG to the docking point
/// @param w_mps  v_ds - v_q [m/s], velocity relative to the docking point
/// @param a_q    acceleration of the docking point [m/s^2]
/// @param max_acc the command norm limit [m/s^2]
EnvelopeResult applySafetyEnvelope(const SafetyEnvelopeParams& p, const Vec3& a_cmd, const Vec3& r_m, const Vec3& w_mps,
                                   const Vec3& a_q, double max_acc) noexcept;

}  // namespace mobidock::guidance
