// SPDX-License-Identifier: Apache-2.0
#include "mobidock/sim/sensors.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace mobidock::sim {

using estimation::Measurement;
using estimation::MeasurementKind;

Status SensorParams::validate() const {
  auto rate = [](const char* name, double r) {
    return (r > 0.0 && r <= 1000.0) ? Status::ok() : Status::invalid(std::string("sensors.") + name + ".rate_hz must be in (0, 1000], got " + std::to_string(r));
  };
  auto sigma = [](const char* name, double s) {
    return (s >= 0.0 && std::isfinite(s)) ? Status::ok() : Status::invalid(std::string("sensors.") + name + " must be >= 0, got " + std::to_string(s));
  };
  // Angles are held in radians but keyed and reported in degrees, as in the YAML.
  auto sigmaDeg = [&sigma](const char* name, double rad) { return sigma(name, geo::radToDeg(rad)); };
  for (const Status& s : {rate("ds_nav", ds_nav.rate_hz), rate("usbl", usbl.rate_hz), rate("telemetry", telemetry.rate_hz), rate("marker", marker.rate_hz),
                          sigma("ds_nav.position_sigma_m", ds_nav.position_sigma_m),
                          sigma("ds_nav.position_white_sigma_m", ds_nav.position_white_sigma_m), sigma("usbl.range_sigma_m", usbl.range_sigma_m),
                          sigma("ds_nav.velocity_sigma_mps", ds_nav.velocity_sigma_mps),
                          sigmaDeg("ds_nav.attitude_sigma_deg", ds_nav.attitude_sigma_rad),
                          sigmaDeg("usbl.bearing_sigma_deg", usbl.bearing_sigma_rad), sigma("telemetry.position_sigma_m", telemetry.position_sigma_m),
                          sigma("telemetry.velocity_sigma_mps", telemetry.velocity_sigma_mps),
                          sigmaDeg("telemetry.attitude_sigma_deg", telemetry.attitude_sigma_rad),
                          sigma("marker.sigma_m", marker.sigma_m), sigmaDeg("marker.angle_sigma_deg", marker.angle_sigma_rad)}) {
    if (!s) return s;
  }
  if (!(ds_nav.position_tau_s > 0.0 && std::isfinite(ds_nav.position_tau_s)))
    return Status::invalid("sensors.ds_nav.position_tau_s must be > 0, got " + std::to_string(ds_nav.position_tau_s));
  if (!(usbl.outlier_probability >= 0.0 && usbl.outlier_probability < 1.0))
    return Status::invalid("sensors.usbl.outlier_probability must be in [0, 1)");
  if (!(marker.max_range_m > 0.0 && marker.visibility_m > 0.0)) return Status::invalid("sensors.marker.max_range_m and visibility_m must be > 0");
  if (!(marker.half_fov_rad > 0.0 && marker.half_fov_rad < geo::kPi / 2)) return Status::invalid("sensors.marker.half_fov_deg must be in (0, 90)");
  const auto ch = channels();
  const char* names[] = {"ds_nav", "usbl", "telemetry", "marker", "planned_course", "sv_usbl"};
  if (!(sv_usbl.rate_hz > 0.0 && sv_usbl.rate_hz <= 100.0)) return Status::invalid("sensors.sv_usbl.rate_hz must be in (0, 100]");
  if (!(sv_usbl.base_sigma_m >= 0.0 && sv_usbl.range_fraction >= 0.0 && std::isfinite(sv_usbl.base_sigma_m + sv_usbl.range_fraction)))
    return Status::invalid("sensors.sv_usbl.base_sigma_m and range_fraction must be >= 0");
  for (int i = 0; i < estimation::kMeasurementKinds; ++i) {
    if (Status s = ch[i].validate(std::string("sensors.") + names[i]); !s) return s;
  }
  return Status::ok();
}

std::array<comms::ChannelParams, estimation::kMeasurementKinds> SensorParams::channels() const {
  std::array<comms::ChannelParams, estimation::kMeasurementKinds> c{};
  c[static_cast<int>(MeasurementKind::kDsNavigation)] = {ds_nav.latency_s, 0.0};
  c[static_cast<int>(MeasurementKind::kUsblRelative)] = {usbl.latency_s, usbl.loss_probability};
  c[static_cast<int>(MeasurementKind::kTelemetry)] = {telemetry.latency_s, telemetry.loss_probability};
  c[static_cast<int>(MeasurementKind::kMarker)] = {marker.latency_s, 0.0};
  c[static_cast<int>(MeasurementKind::kPlannedCourse)] = {0.0, 0.0};  // not a sensor
  c[static_cast<int>(MeasurementKind::kUsblGeographic)] = {sv_usbl.latency_s, sv_usbl.loss_probability};
  return c;
}

SensorSuite::SensorSuite(const SensorParams& p, const VehicleDescription& ds, const VehicleDescription& tauv,
                         const geo::LocalTangentPlane& ltp, std::uint64_t seed)
    : p_(p), ltp_(&ltp), rng_(seed) {
  if (Status s = p.validate(); !s) throw std::invalid_argument(s.message());
  auto need = [](const std::optional<geo::Pose>& f, const VehicleDescription& v, const char* name) {
    if (!f) throw std::invalid_argument(v.source + ": needs a '" + name + "' link for the simulated sensors");
    return *f;
  };
  const double sp = p_.ds_nav.position_sigma_m;
  nav_error_ = Vec3(gauss(sp), gauss(sp), gauss(sp));  // stationary start
  ds_usbl_ = need(ds.usbl, ds, "usbl");
  tauv_usbl_ = need(tauv.usbl, tauv, "usbl");
  ds_camera_ = need(ds.camera, ds, "camera");
  tauv_marker_ = need(tauv.marker_board, tauv, "marker_board");
}

bool SensorSuite::due(double t, double rate_hz, double& next) {
  if (t + 1e-9 < next) return false;
  next += 1.0 / rate_hz;
  if (next <= t) next = t + 1.0 / rate_hz;  // never a burst after a gap
  return true;
}

Quat SensorSuite::noisyRotation(const Quat& q, double sigma) {
  const Vec3 e(gauss(sigma), gauss(sigma), gauss(sigma));
  const double a = e.norm();
  if (a < 1e-15) return q;
  return (Quat(Eigen::AngleAxisd(a, e / a)) * q).normalized();
}

void SensorSuite::sample(double t, const geo::KinematicState& ds, const geo::KinematicState& tauv, comms::MeasurementBus& bus) {
  if (due(t, p_.ds_nav.rate_hz, next_nav_)) {
    Measurement m;
    m.kind = MeasurementKind::kDsNavigation;
    m.t_valid_s = t;
    const double a = std::exp(-(t - last_nav_t_) / p_.ds_nav.position_tau_s);
    const double sp = p_.ds_nav.position_sigma_m * std::sqrt(1.0 - a * a);
    nav_error_ = a * nav_error_ + Vec3(gauss(sp), gauss(sp), gauss(sp));
    last_nav_t_ = t;
    const double sw = p_.ds_nav.position_white_sigma_m;
    m.pose.position = ds.pose.position + nav_error_ + Vec3(gauss(sw), gauss(sw), gauss(sw));
    m.pose.orientation = noisyRotation(ds.pose.orientation, p_.ds_nav.attitude_sigma_rad);
    m.velocity = ds.twist.linear + Vec3(gauss(p_.ds_nav.velocity_sigma_mps), gauss(p_.ds_nav.velocity_sigma_mps), gauss(p_.ds_nav.velocity_sigma_mps));
    m.angular_velocity = ds.twist.angular;
    m.position_sigma_m = p_.ds_nav.position_sigma_m;
    m.velocity_sigma_mps = p_.ds_nav.velocity_sigma_mps;
    m.angle_sigma_rad = p_.ds_nav.attitude_sigma_rad;
    bus.send(m, uniform());
  }
  if (due(t, p_.usbl.rate_hz, next_usbl_)) {
    const geo::Pose T_local_from_usbl = ds.pose * ds_usbl_;
    const Vec3 target = tauv.pose.transformPoint(tauv_usbl_.position);
    const Vec3 rel = T_local_from_usbl.inverse().transformPoint(target);
    Measurement m;
    m.kind = MeasurementKind::kUsblRelative;
    m.t_valid_s = t;
    m.range_m = rel.norm() + gauss(p_.usbl.range_sigma_m);
    if (uniform() < p_.usbl.outlier_probability) m.range_m += gauss(p_.usbl.outlier_sigma_m);
    m.azimuth_rad = std::atan2(rel.y(), rel.x()) + gauss(p_.usbl.bearing_sigma_rad);
    m.elevation_rad = std::atan2(rel.z(), std::hypot(rel.x(), rel.y())) + gauss(p_.usbl.bearing_sigma_rad);
    m.position_sigma_m = p_.usbl.range_sigma_m;
    m.angle_sigma_rad = p_.usbl.bearing_sigma_rad;
    bus.send(m, uniform());
  }
  if (due(t, p_.telemetry.rate_hz, next_tel_)) {
    Measurement m;
    m.kind = MeasurementKind::kTelemetry;
    m.t_valid_s = t;
    const double s = p_.telemetry.position_sigma_m;
    m.geodetic = ltp_->toGeodetic(tauv.pose.position + Vec3(gauss(s), gauss(s), gauss(0.1 * s)));
    m.pose.orientation = noisyRotation(tauv.pose.orientation, p_.telemetry.attitude_sigma_rad);
    const double sv = p_.telemetry.velocity_sigma_mps;
    m.velocity = tauv.twist.linear + Vec3(gauss(sv), gauss(sv), gauss(sv));
    m.position_sigma_m = s;
    m.velocity_sigma_mps = sv;
    m.angle_sigma_rad = p_.telemetry.attitude_sigma_rad;
    bus.send(m, uniform());
  }
  if (!sv_position_) sv_position_ = Vec3(ds.pose.position.x(), ds.pose.position.y(), 0.0);
  if (p_.sv_usbl.enabled && due(t, p_.sv_usbl.rate_hz, next_sv_)) {
    const Vec3 target = tauv.pose.transformPoint(tauv_usbl_.position);
    const double s = p_.sv_usbl.base_sigma_m + p_.sv_usbl.range_fraction * (target - *sv_position_).norm();
    Measurement m;
    m.kind = MeasurementKind::kUsblGeographic;
    m.t_valid_s = t;
    m.geodetic = ltp_->toGeodetic(target + Vec3(gauss(s), gauss(s), gauss(s)));
    m.position_sigma_m = s;
    bus.send(m, uniform());
  }
  if (due(t, p_.marker.rate_hz, next_marker_)) {
    const geo::Pose T_cam_from_marker = (ds.pose * ds_camera_).inverse() * (tauv.pose * tauv_marker_);
    const Vec3 pc = T_cam_from_marker.position;
    const double range = pc.norm();
    const double max_range = std::min(p_.marker.max_range_m, p_.marker.visibility_m);
    const bool in_fov = pc.z() > 0.0 && std::atan2(std::hypot(pc.x(), pc.y()), pc.z()) <= p_.marker.half_fov_rad;
    if (range <= max_range && in_fov) {
      Measurement m;
      m.kind = MeasurementKind::kMarker;
      m.t_valid_s = t;
      const double s = p_.marker.sigma_m;
      m.pose.position = pc + Vec3(gauss(s), gauss(s), gauss(s));
      m.pose.orientation = noisyRotation(T_cam_from_marker.orientation, p_.marker.angle_sigma_rad);
      m.position_sigma_m = s;
      m.angle_sigma_rad = p_.marker.angle_sigma_rad;
      bus.send(m, uniform());
    }
  }
}

}  // namespace mobidock::sim
