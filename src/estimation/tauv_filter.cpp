// SPDX-License-Identifier: Apache-2.0
#include "mobidock/estimation/tauv_filter.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace mobidock::estimation {

const char* toString(FuseStatus s) {
  switch (s) {
    case FuseStatus::kFused: return "fused";
    case FuseStatus::kStored: return "stored";
    case FuseStatus::kRejectedByGate: return "rejected_by_gate";
    case FuseStatus::kNonFinite: return "non_finite";
    case FuseStatus::kTooOld: return "too_old";
    case FuseStatus::kNoDsPose: return "no_ds_pose";
    case FuseStatus::kFilterFault: return "filter_fault";
    case FuseStatus::kNotConfigured: return "not_configured";
  }
  return "unknown";
}

double chiSquareQuantile(double p, int k) {
  // Normal quantile: Abramowitz & Stegun 26.2.23 (|error| < 4.5e-4).
  const double q = p < 0.5 ? p : 1.0 - p;
  const double t = std::sqrt(-2.0 * std::log(q));
  double z = t - (2.515517 + 0.802853 * t + 0.010328 * t * t) / (1.0 + 1.432788 * t + 0.189269 * t * t + 0.001308 * t * t * t);
  if (p < 0.5) z = -z;
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

namespace {

/// A fixed-capacity ring of T, oldest first. Allocates once, in the constructor.
template <typename T>
class Ring {
 public:
  explicit Ring(int capacity) : data_(capacity) {}
  int size() const { return size_; }
  int capacity() const { return static_cast<int>(data_.size()); }
  T& operator[](int i) { return data_[(begin_ + i) % capacity()]; }
  const T& operator[](int i) const { return data_[(begin_ + i) % capacity()]; }
  void popFront() {
    begin_ = (begin_ + 1) % capacity();
    --size_;
  }
  void pushBack(const T& x) {
    if (size_ == capacity()) popFront();  // the oldest goes first
    data_[(begin_ + size_) % capacity()] = x;
    ++size_;
  }
  void truncate(int n) { size_ = std::min(size_, n); }
  void clear() { begin_ = size_ = 0; }

 private:
  std::vector<T> data_;
  int begin_ = 0, size_ = 0;
};

struct Snapshot {
  double t = 0.0;
  TauvState x;
  Mat12 P = Mat12::Identity();
};

struct DsPose {
  double t = 0.0;
  geo::Pose pose;
};

template <int M>
Eigen::Matrix<double, M, 1> subtract(const Eigen::Matrix<double, M, 1>& a, const Eigen::Matrix<double, M, 1>& b) {
  return a - b;
}

}  // namespace

struct TauvFilter::Impl {
  TauvFilterParams p;
  const geo::LocalTangentPlane* ltp = nullptr;
  Ukf<TauvState, 12> ukf;
  Ring<Snapshot> snaps{1024};
  Ring<Measurement> log{1024};
  Ring<DsPose> ds{512};
  std::array<double, 10> gate{};  // by measurement dimension
};

TauvFilter::TauvFilter() = default;
TauvFilter::~TauvFilter() = default;

Status TauvFilterParams::validate() const {
  auto pos = [](const char* n, double v) {
    return (v > 0.0 && std::isfinite(v)) ? Status::ok() : Status::invalid(std::string("filter.") + n + " must be > 0, got " + std::to_string(v));
  };
  for (const Status& s : {pos("accel_noise", accel_noise), pos("angular_accel_noise", angular_accel_noise),
                          pos("max_predict_step_s", max_predict_step_s), pos("history_s", history_s),
                          pos("init_position_sigma_m", init_position_sigma_m), pos("init_yaw_sigma_rad", init_yaw_sigma_rad),
                          pos("init_tilt_sigma_rad", init_tilt_sigma_rad), pos("init_speed_sigma_mps", init_speed_sigma_mps),
                          pos("init_rate_sigma_radps", init_rate_sigma_radps), pos("plan_speed_sigma_mps", plan_speed_sigma_mps),
                          pos("plan_depth_sigma_m", plan_depth_sigma_m)}) {
    if (!s) return s;
  }
  if (!(ds_position_sigma_m >= 0.0 && std::isfinite(ds_position_sigma_m))) {
    return Status::invalid("filter.ds_position_sigma_m must be >= 0, got " + std::to_string(ds_position_sigma_m));
  }
  if (!(gate_probability > 0.5 && gate_probability < 1.0))
    return Status::invalid("filter.gate_probability must be in (0.5, 1), got " + std::to_string(gate_probability));
  if (!(plan_rate_hz >= 0.0 && plan_rate_hz <= 100.0)) return Status::invalid("filter.plan_rate_hz must be in [0, 100]");
  if (!(history_s <= 60.0)) return Status::invalid("filter.history_s must be <= 60 (the history is fixed-size)");
  if (!plan.start.allFinite() || !std::isfinite(plan.yaw_rad) || !(plan.speed_mps >= 0.0)) return Status::invalid("filter.plan must be finite");
  return Status::ok();
}

Status TauvFilter::configure(const TauvFilterParams& p, const geo::LocalTangentPlane& ltp) {
  configured_ = false;
  if (Status s = p.validate(); !s) return s;
  auto impl = std::make_unique<Impl>();
  impl->p = p;
  impl->ltp = &ltp;
  if (!impl->ukf.configure(p.ukf)) return Status::invalid("filter.ukf: alpha, kappa give N + lambda <= 0");
  for (int m = 1; m < 10; ++m) impl->gate[m] = chiSquareQuantile(p.gate_probability, m);
  // Prior from the planned course.
  TauvState x;
  x.p = p.plan.start;
  x.q = geo::quatFromRpy(0, 0, p.plan.yaw_rad);
  x.v = p.plan.speed_mps * Vec3(std::cos(p.plan.yaw_rad), std::sin(p.plan.yaw_rad), 0.0);
  Vec12 sd;
  const double ps = p.init_position_sigma_m, ts = p.init_tilt_sigma_rad, vs = p.init_speed_sigma_mps, ws = p.init_rate_sigma_radps;
  sd << ps, ps, ps, ts, ts, p.init_yaw_sigma_rad, vs, vs, vs, ws, ws, ws;
  impl->ukf.reset(x, sd.cwiseAbs2().asDiagonal());
  impl_ = std::move(impl);
  t_ = p.plan.t0_s;
  next_plan_t_ = t_ + (p.plan_rate_hz > 0.0 ? 1.0 / p.plan_rate_hz : 0.0);
  counters_ = FilterCounters{};
  configured_ = true;
  snapshot();
  return Status::ok();
}

const TauvState& TauvFilter::state() const { return impl_->ukf.state(); }
const Mat12& TauvFilter::covariance() const { return impl_->ukf.covariance(); }

geo::KinematicState TauvFilter::estimate() const {
  const TauvState& x = impl_->ukf.state();
  geo::KinematicState k;
  k.pose.position = x.p;
  k.pose.orientation = x.q;
  k.twist.linear = x.v;
  k.twist.angular = x.w;
  k.linear_acc = x.w.cross(x.v);
  return k;
}

// Invariant: the snapshot at time T holds the state after every logged measurement valid at
// or before T, so a late measurement restores the last snapshot strictly before its time and
// replays everything after it. One snapshot per time: a newer one at the same time replaces it.
void TauvFilter::snapshot() noexcept {
  Impl& im = *impl_;
  while (im.snaps.size() > 1 && im.snaps[1].t < t_ - im.p.history_s) im.snaps.popFront();
  const Snapshot now{t_, im.ukf.state(), im.ukf.covariance()};
  if (im.snaps.size() > 0 && im.snaps[im.snaps.size() - 1].t == t_) {
    im.snaps[im.snaps.size() - 1] = now;
  } else {
    im.snaps.pushBack(now);
  }
}

void TauvFilter::advance(double t) noexcept {
  Impl& im = *impl_;
  while (t_ < t) {
    const double dt = std::min(im.p.max_predict_step_s, t - t_);
    const Mat12 Q = processNoise(im.p.accel_noise, im.p.angular_accel_noise, dt);
    if (im.ukf.predict([dt](const TauvState& x) { return TauvState::propagate(x, dt); }, Q) != UkfStatus::kOk) {
      ++counters_.predict_faults;
    }
    t_ += dt;
    if (t - t_ < 1e-12) t_ = t;
  }
}

std::optional<geo::Pose> TauvFilter::dsPoseAt(double t) const noexcept {
  const Ring<DsPose>& d = impl_->ds;
  if (d.size() == 0) return std::nullopt;
  if (t <= d[0].t) return d[0].t - t < 0.5 ? std::optional<geo::Pose>(d[0].pose) : std::nullopt;
  for (int i = d.size() - 1; i >= 0; --i) {
    if (d[i].t <= t) {
      if (i + 1 == d.size()) return t - d[i].t < 0.5 ? std::optional<geo::Pose>(d[i].pose) : std::nullopt;
      const double a = (t - d[i].t) / std::max(d[i + 1].t - d[i].t, 1e-9);
      geo::Pose out;
      out.position = (1 - a) * d[i].pose.position + a * d[i + 1].pose.position;
      out.orientation = d[i].pose.orientation.slerp(a, d[i + 1].pose.orientation);
      return out;
    }
  }
  return std::nullopt;
}

namespace {
bool finiteMeasurement(const Measurement& m) {
  return std::isfinite(m.t_valid_s) && m.pose.isFinite() && m.velocity.allFinite() && m.angular_velocity.allFinite() &&
         std::isfinite(m.geodetic.latitude_deg) && std::isfinite(m.geodetic.longitude_deg) && std::isfinite(m.geodetic.altitude_m) &&
         std::isfinite(m.range_m) && std::isfinite(m.azimuth_rad) && std::isfinite(m.elevation_rad) &&
         std::isfinite(m.position_sigma_m) && std::isfinite(m.angle_sigma_rad) && std::isfinite(m.velocity_sigma_mps) &&
         m.position_sigma_m >= 0.0 && m.angle_sigma_rad >= 0.0 && m.velocity_sigma_mps >= 0.0;
}
}  // namespace

FuseStatus TauvFilter::apply(const Measurement& m) noexcept {
  Impl& im = *impl_;
  UkfStatus s = UkfStatus::kOk;
  double nis = 0.0;
  switch (m.kind) {
    case MeasurementKind::kDsNavigation: return FuseStatus::kStored;
    case MeasurementKind::kPlannedCourse: {
      using V2 = Eigen::Matrix<double, 2, 1>;
      const V2 z(m.range_m, m.pose.position.z());
      const V2 sd(im.p.plan_speed_sigma_mps, im.p.plan_depth_sigma_m);
      s = im.ukf.update<2>([](const TauvState& x) { return V2(x.v.norm(), x.p.z()); }, subtract<2>, z,
                           Eigen::Matrix2d(sd.cwiseAbs2().asDiagonal()), im.gate[2], &nis);
      break;
    }
    case MeasurementKind::kTelemetry: {
      using V9 = Eigen::Matrix<double, 9, 1>;
      V9 z;
      z << im.ltp->toLocal(m.geodetic), m.velocity, Vec3::Zero();
      const Quat q_meas = m.pose.orientation;
      V9 sd;
      const double ps = std::max(m.position_sigma_m, 1e-3), vs = std::max(m.velocity_sigma_mps, 1e-4), as = std::max(m.angle_sigma_rad, 1e-5);
      sd << ps, ps, ps, vs, vs, vs, as, as, as;
      s = im.ukf.update<9>(
          [&q_meas](const TauvState& x) {
            V9 h;
            h << x.p, x.v, geo::rotationError(q_meas, x.q);
            return h;
          },
          subtract<9>, z, Eigen::Matrix<double, 9, 9>(sd.cwiseAbs2().asDiagonal()), im.gate[9], &nis);
      break;
    }
    case MeasurementKind::kUsblRelative: {
      const std::optional<geo::Pose> ds = dsPoseAt(m.t_valid_s);
      if (!ds) return FuseStatus::kNoDsPose;
      // Converted measurement: (range, azimuth, elevation) -> a Cartesian position in the
      // USBL frame, with the covariance mapped through the Jacobian at the measured values.
      // The model is then linear in the TAUV position; the spherical form is badly
      // nonlinear at the steep angles of a DS above the TAUV (azimuth ill-defined overhead).
      using V3 = Eigen::Matrix<double, 3, 1>;
      const geo::Pose usbl_from_local = ((*ds) * im.p.ds_usbl).inverse();
      const Vec3 transponder = im.p.tauv_transponder;
      const double r = m.range_m, az = m.azimuth_rad, el = m.elevation_rad;
      const double ca = std::cos(az), sa = std::sin(az), ce = std::cos(el), se = std::sin(el);
      const V3 z(r * ce * ca, r * ce * sa, r * se);
      Eigen::Matrix3d J;  // d(x,y,z)/d(r,az,el)
      J << ce * ca, -r * ce * sa, -r * se * ca, ce * sa, r * ce * ca, -r * se * sa, se, 0.0, r * ce;
      const double ds_sigma = im.p.ds_position_sigma_m;  // DS position uncertainty folded into the fix
      const double sr = std::max(m.position_sigma_m, 1e-3), sb = std::max(m.angle_sigma_rad, 1e-5);
      const Eigen::Matrix3d R = J * Eigen::Vector3d(sr * sr, sb * sb, sb * sb).asDiagonal() * J.transpose() +
                                ds_sigma * ds_sigma * Eigen::Matrix3d::Identity();
      s = im.ukf.update<3>([&](const TauvState& x) { return V3(usbl_from_local.transformPoint(x.p + x.q * transponder)); },
                           subtract<3>, z, R, im.gate[3], &nis);
      break;
    }
    case MeasurementKind::kUsblGeographic: {
      // Absolute fix of the transponder from the SV, projected into the local frame.
      using V3 = Eigen::Matrix<double, 3, 1>;
      const Vec3 transponder = im.p.tauv_transponder;
      const V3 z = im.ltp->toLocal(m.geodetic);
      const double sp = std::max(m.position_sigma_m, 1e-3);
      s = im.ukf.update<3>([&](const TauvState& x) { return V3(x.p + x.q * transponder); }, subtract<3>, z,
                           Eigen::Matrix3d(sp * sp * Eigen::Matrix3d::Identity()), im.gate[3], &nis);
      break;
    }
    case MeasurementKind::kMarker: {
      const std::optional<geo::Pose> ds = dsPoseAt(m.t_valid_s);
      if (!ds) return FuseStatus::kNoDsPose;
      using V6 = Eigen::Matrix<double, 6, 1>;
      const geo::Pose cam_from_local = ((*ds) * im.p.ds_camera).inverse();
      const geo::Pose marker = im.p.tauv_marker;
      const Quat q_meas = m.pose.orientation;
      V6 z;
      z << m.pose.position, Vec3::Zero();
      V6 sd;
      const double ps = std::max(m.position_sigma_m, 1e-4), as = std::max(m.angle_sigma_rad, 1e-5);
      sd << ps, ps, ps, as, as, as;
      s = im.ukf.update<6>(
          [&](const TauvState& x) {
            geo::Pose tauv;
            tauv.position = x.p;
            tauv.orientation = x.q;
            const geo::Pose pred = cam_from_local * tauv * marker;
            V6 h;
            h << pred.position, geo::rotationError(q_meas, pred.orientation);
            return h;
          },
          subtract<6>, z, Eigen::Matrix<double, 6, 6>(sd.cwiseAbs2().asDiagonal()), im.gate[6], &nis);
      break;
    }
  }
  last_nis_ = nis;
  switch (s) {
    case UkfStatus::kOk: return FuseStatus::kFused;
    case UkfStatus::kRejectedByGate: return FuseStatus::kRejectedByGate;
    case UkfStatus::kNonFinite: return FuseStatus::kNonFinite;
    case UkfStatus::kNotPositiveDefinite: return FuseStatus::kFilterFault;
  }
  return FuseStatus::kFilterFault;
}

FuseStatus TauvFilter::count(MeasurementKind kind, FuseStatus s) noexcept {
  const int k = static_cast<int>(kind);
  switch (s) {
    case FuseStatus::kFused: ++counters_.fused[k]; break;
    case FuseStatus::kRejectedByGate: ++counters_.gated[k]; break;
    case FuseStatus::kNonFinite: ++counters_.non_finite[k]; break;
    case FuseStatus::kTooOld: ++counters_.too_old[k]; break;
    case FuseStatus::kNoDsPose: ++counters_.no_ds_pose[k]; break;
    case FuseStatus::kFilterFault: ++counters_.faults[k]; break;
    case FuseStatus::kStored:
    case FuseStatus::kNotConfigured: break;
  }
  return s;
}

FuseStatus TauvFilter::fuse(const Measurement& m) noexcept {
  if (!configured_) return FuseStatus::kNotConfigured;
  Impl& im = *impl_;
  if (!finiteMeasurement(m)) return count(m.kind, FuseStatus::kNonFinite);
  if (m.kind == MeasurementKind::kDsNavigation) {
    // Keep the DS poses in time order (they arrive in order; an old one is dropped).
    if (im.ds.size() > 0 && m.t_valid_s <= im.ds[im.ds.size() - 1].t) return FuseStatus::kStored;
    im.ds.pushBack(DsPose{m.t_valid_s, m.pose});
    return FuseStatus::kStored;
  }
  if (m.t_valid_s < t_ - im.p.history_s) return count(m.kind, FuseStatus::kTooOld);
  // Keep the log inside the window.
  while (im.log.size() > 0 && im.log[0].t_valid_s < t_ - im.p.history_s) im.log.popFront();

  if (m.t_valid_s >= t_) {
    advance(m.t_valid_s);
    const FuseStatus s = apply(m);
    im.log.pushBack(m);
    snapshot();
    return count(m.kind, s);
  }

  // Late: restore the last snapshot strictly before its validity and replay from there.
  int si = -1;
  for (int i = im.snaps.size() - 1; i >= 0; --i) {
    if (im.snaps[i].t < m.t_valid_s) {
      si = i;
      break;
    }
  }
  if (si < 0) return count(m.kind, FuseStatus::kTooOld);
  ++counters_.replays;
  const double t_end = t_;
  const Snapshot start = im.snaps[si];
  im.snaps.truncate(si + 1);
  im.ukf.reset(start.x, start.P);
  t_ = start.t;
  // Insert m into the log in time order (after equal times: arrival order).
  if (im.log.size() == im.log.capacity()) im.log.popFront();
  int pos = im.log.size();
  while (pos > 0 && im.log[pos - 1].t_valid_s > m.t_valid_s) --pos;
  im.log.pushBack(m);
  for (int i = im.log.size() - 1; i > pos; --i) im.log[i] = im.log[i - 1];
  im.log[pos] = m;
  FuseStatus result = FuseStatus::kFused;
  for (int i = 0; i < im.log.size(); ++i) {
    const Measurement& e = im.log[i];
    if (e.t_valid_s <= start.t) continue;
    advance(e.t_valid_s);
    const FuseStatus s = apply(e);
    if (i == pos) result = s;
    snapshot();
  }
  advance(t_end);
  snapshot();
  return count(m.kind, result);  // the replayed ones were counted when first fused
}

void TauvFilter::predictTo(double t_s) noexcept {
  if (!configured_ || !std::isfinite(t_s)) return;
  const TauvFilterParams& p = impl_->p;
  if (p.plan_rate_hz > 0.0) {
    while (next_plan_t_ <= t_s) {
      Measurement m;
      m.kind = MeasurementKind::kPlannedCourse;
      m.t_valid_s = next_plan_t_;
      m.range_m = p.plan.speed_mps;
      m.pose.position.z() = p.plan.start.z();
      fuse(m);
      next_plan_t_ += 1.0 / p.plan_rate_hz;
    }
  }
  if (t_s > t_) {
    advance(t_s);
    snapshot();
  }
}

}  // namespace mobidock::estimation
