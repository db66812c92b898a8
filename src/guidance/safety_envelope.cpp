// SPDX-License-Identifier: Apache-2.0
#include "mobidock/guidance/safety_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace mobidock::guidance {

double SpeedProfile::limit(double d_m) const noexcept {
  return std::clamp(min_mps + slope_per_s * (d_m - start_m), min_mps, max_mps);
}

double SpeedProfile::derivative(double d_m) const noexcept {
  const double v = min_mps + slope_per_s * (d_m - start_m);
  return (v > min_mps && v < max_mps) ? slope_per_s : 0.0;
}

Status SpeedProfile::validate(const char* name) const {
  const std::string n = std::string("guidance.envelope.") + name;
  if (!(min_mps >= 0.05 && min_mps <= 5.0))
    return Status::invalid(n + ".min_mps must be in [0.05, 5] m/s (>= the docking criterion's 0.05 m/s), got " +
                           formatNumber(min_mps));
  if (!(max_mps >= min_mps && max_mps <= 20.0))
    return Status::invalid(n + ".max_mps must be in [min_mps, 20] m/s, got " + formatNumber(max_mps));
  if (!(slope_per_s > 0.0 && slope_per_s <= 10.0))
    return Status::invalid(n + ".slope_per_s must be in (0, 10] 1/s, got " + formatNumber(slope_per_s));
  if (!(start_m >= 0.0 && start_m <= 100.0))
    return Status::invalid(n + ".start_m must be in [0, 100] m, got " + formatNumber(start_m));
  return Status::ok();
}

Status SafetyEnvelopeParams::validate() const {
  if (Status s = closing.validate("closing"); !s) return s;
  if (Status s = relative.validate("relative"); !s) return s;
  if (!(time_constant_s >= 0.05 && time_constant_s <= 100.0))
    return Status::invalid("guidance.envelope.time_constant_s must be in [0.05, 100] s, got " + formatNumber(time_constant_s));
  return Status::ok();
}

const char* toString(EnvelopeStatus s) {
  switch (s) {
    case EnvelopeStatus::kInactive: return "inactive";
    case EnvelopeStatus::kLimited: return "limited";
    case EnvelopeStatus::kSaturated: return "saturated";
  }
  return "unknown";
}

namespace {

/// Half-space n . a <= b with |n| = 1.
struct HalfSpace {
  Vec3 n = Vec3::Zero();
  double b = 0.0;
  bool active = false;
  bool holds(const Vec3& a) const { return !active || n.dot(a) <= b + 1e-12; }
  Vec3 project(const Vec3& a) const { return a - std::max(0.0, n.dot(a) - b) * n; }
};

/// Euclidean projection of a on the intersection of two half-spaces (each may be inactive).
/// A QP with two constraints: the answer is a itself, the projection on one plane if it
/// satisfies the other, else the projection on the line where both planes meet.
Vec3 projectOnBoth(const Vec3& a, const HalfSpace& h1, const HalfSpace& h2) {
  if (h1.holds(a) && h2.holds(a)) return a;
  bool have = false;
  Vec3 best = a;
  for (const HalfSpace* h : {&h1, &h2}) {
    if (!h->active || h->holds(a)) continue;
    const Vec3 p = h->project(a);
    if (h1.holds(p) && h2.holds(p) && (!have || (p - a).squaredNorm() < (best - a).squaredNorm())) {
      best = p;
      have = true;
    }
  }
  if (have) return best;
  // Both active: a - [n1 n2] G^-1 ([n1 n2]^T a - b), G the Gram matrix.
  const double g12 = h1.n.dot(h2.n);
  const double det = 1.0 - g12 * g12;
  if (det < 1e-9) return h1.b <= h2.b ? h1.project(a) : h2.project(a);  // parallel: the tighter one
  const double e1 = h1.n.dot(a) - h1.b, e2 = h2.n.dot(a) - h2.b;
  const double l1 = (e1 - g12 * e2) / det, l2 = (e2 - g12 * e1) / det;
  return a - l1 * h1.n - l2 * h2.n;
}

}  // namespace

EnvelopeResult applySafetyEnvelope(const SafetyEnvelopeParams& p, const Vec3& a_cmd, const Vec3& r_m, const Vec3& w_mps,
                                   const Vec3& a_q, double max_acc) noexcept {
  EnvelopeResult out;
  out.linear_acc = a_cmd;
  // stableNorm: a finite speed of 1e200 m/s must not overflow into an inf (and then NaN) limit.
  const double d = r_m.stableNorm();
  const double s = w_mps.stableNorm();
  out.distance_m = d;
  out.relative_speed_mps = s;
  out.closing_limit_mps = p.closing.limit(d);
  out.relative_limit_mps = p.relative.limit(d);
  if (!p.enabled || !a_cmd.allFinite() || !r_m.allFinite() || !w_mps.allFinite() || !a_q.allFinite()) return out;
  const double tau = p.time_constant_s;
  const bool have_dir = d > 1e-6;
  const Vec3 u = have_dir ? Vec3(r_m / d) : Vec3::Zero();
  const double c = u.dot(w_mps);
  out.closing_speed_mps = c;

  // Constraints on a (not a_rel): n . a <= bound + n . a_q.
  HalfSpace hc, hr;
  if (have_dir) {
    hc.active = true;
    hc.n = u;
    hc.b = (out.closing_limit_mps - c) / tau - p.closing.derivative(d) * c + u.dot(a_q);
  }
  if (s > 1e-9) {
    hr.active = true;
    hr.n = w_mps / s;
    hr.b = (out.relative_limit_mps - s) / tau - p.relative.derivative(d) * c + hr.n.dot(a_q);
  }
  if (hc.holds(a_cmd) && hr.holds(a_cmd)) return out;

  Vec3 a = projectOnBoth(a_cmd, hc, hr);
  out.status = EnvelopeStatus::kLimited;
  if (a.norm() > max_acc) {
    // The smallest command that keeps both limits is a_min (the projection of 0). If it fits
    // the acceleration bound, the segment from a_min to a lies in both half-spaces (convex),
    // so the point where it leaves the ball keeps both limits: with one limit active this
    // keeps the braking and shortens the sideways part. If a_min does not fit, braking is
    // all there is, clipped to the bound.
    const Vec3 a_min = projectOnBoth(Vec3::Zero(), hc, hr);
    const double n_min = a_min.stableNorm();
    if (n_min >= max_acc) {
      a = n_min > 0.0 ? Vec3(a_min * (max_acc / n_min)) : a_min;
      out.status = EnvelopeStatus::kSaturated;
    } else {
      // |a_min + t (a - a_min)| = max_acc for the t in (0, 1): the positive root.
      const Vec3 dv = a - a_min;
      const double qa = dv.squaredNorm(), qb = 2.0 * a_min.dot(dv), qc = n_min * n_min - max_acc * max_acc;
      const double t = qa > 0.0 ? std::clamp((-qb + std::sqrt(std::max(0.0, qb * qb - 4.0 * qa * qc))) / (2.0 * qa), 0.0, 1.0) : 0.0;
      a = a_min + t * dv;
    }
  }
  out.linear_acc = a;
  return out;
}

}  // namespace mobidock::guidance
