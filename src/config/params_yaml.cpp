// SPDX-License-Identifier: Apache-2.0
#include "mobidock/config/params_yaml.hpp"

namespace mobidock::config {

using guidance::LawType;

void readVec3(const MapReader& m, const std::string& key, geo::Vec3& out) {
  const MapReader c = m.child(key);
  c.read("x", out.x());
  c.read("y", out.y());
  c.read("z", out.z());
}

LawType parseLawType(const MapReader& m, const std::string& key, const std::string& value) {
  if (value == "zem") return LawType::kZem;
  if (value == "pid") return LawType::kPid;
  if (value == "mpc") return LawType::kMpc;
  m.fail(key, "= '" + value + "': expected one of zem, pid, mpc");
}

namespace {

void readZem(const MapReader& m, guidance::ZemParams& p) {
  m.read("navigation_constant", p.navigation_constant);
  m.read("closing_speed", p.closing_speed);
  m.read("closing_gain", p.closing_gain);
  m.read("brake_acc", p.brake_acc);
  m.read("min_closing_speed", p.min_closing_speed);
  m.read("t_go_min", p.t_go_min);
  m.read("t_go_max", p.t_go_max);
  m.read("target_acc_feedforward", p.target_acc_feedforward);
  m.read("max_acc", p.max_acc);
}

void readPid(const MapReader& m, guidance::EscortPidParams& p) {
  m.read("navigation_constant", p.navigation_constant);
  m.read("kp", p.kp);
  m.read("ki", p.ki);
  m.read("kd", p.kd);
  m.read("integral_limit", p.integral_limit);
  m.read("max_acc", p.max_acc);
}

void readSpeedProfile(const MapReader& m, guidance::SpeedProfile& p) {
  m.read("min_mps", p.min_mps);
  m.read("max_mps", p.max_mps);
  m.read("slope_per_s", p.slope_per_s);
  m.read("start_m", p.start_m);
}

void readEnvelope(const MapReader& m, guidance::SafetyEnvelopeParams& p) {
  m.read("enabled", p.enabled);
  m.read("time_constant_s", p.time_constant_s);
  if (auto c = m.optionalChild("closing")) readSpeedProfile(*c, p.closing);
  if (auto r = m.optionalChild("relative")) readSpeedProfile(*r, p.relative);
}

void readMpc(const MapReader& m, guidance::MpcParams& p) {
  m.read("horizon", p.horizon);
  m.read("dt", p.dt);
  m.read("w_dist", p.w_dist);
  m.read("w_vrel", p.w_vrel);
  m.read("w_input", p.w_input);
  m.read("max_acc", p.max_acc);
  m.read("max_evaluations", p.max_evaluations);
  m.read("ftol_rel", p.ftol_rel);
  m.read("max_time_s", p.max_time_s);
  m.read("w_envelope", p.w_envelope);
  m.read("split_axes", p.split_axes);
  std::string alg;
  m.read("algorithm", alg);
  if (alg.empty()) {
    // keep the default
  } else if (alg == "slsqp") p.algorithm = guidance::MpcAlgorithm::kSlsqp;
  else if (alg == "lbfgs") p.algorithm = guidance::MpcAlgorithm::kLbfgs;
  else if (alg == "ccsaq") p.algorithm = guidance::MpcAlgorithm::kCcsaq;
  else if (alg == "mma") p.algorithm = guidance::MpcAlgorithm::kMma;
  else m.fail("algorithm", "= '" + alg + "': expected one of slsqp, lbfgs, ccsaq, mma");
}

}  // namespace

guidance::GuidanceParams loadGuidanceParams(const MapReader& m, const geo::Vec3& dock_offset_in_tauv,
                                            LawType close_range) {
  guidance::GuidanceParams g = guidance::GuidanceParams::paperDefault(dock_offset_in_tauv, close_range);
  m.read("max_linear_acc", g.max_linear_acc);
  m.read("max_angular_acc", g.max_angular_acc);
  m.read("brake_gain", g.brake_gain);
  if (auto a = m.optionalChild("attitude")) {
    a->read("kp", g.attitude.kp);
    a->read("kd", g.attitude.kd);
    a->read("feedforward", g.attitude.feedforward);
    a->read("max_angular_acc", g.attitude.max_angular_acc);
  }
  if (auto e = m.optionalChild("envelope")) readEnvelope(*e, g.envelope);
  if (auto mt = m.optionalChild("metric")) {
    mt->read("attitude_length_m", g.metric.attitude_length_m);
    mt->read("velocity_time_s", g.metric.velocity_time_s);
  }
  // Law parameter blocks shared by every waypoint using that law, overridable per waypoint.
  guidance::ZemParams zem;
  guidance::EscortPidParams pid;
  guidance::MpcParams mpc;
  if (auto z = m.optionalChild("zem")) readZem(*z, zem);
  if (auto p = m.optionalChild("pid")) readPid(*p, pid);
  if (auto c = m.optionalChild("mpc")) readMpc(*c, mpc);
  for (auto& w : g.waypoints) {
    w.zem = zem;
    w.pid = pid;
    w.mpc = mpc;
  }
  if (m.has("waypoints")) {
    g.waypoints.clear();
    const std::vector<MapReader> list = m.sequence("waypoints");
    for (const MapReader& wr : list) {
      guidance::WaypointParams w;
      w.zem = zem;
      w.pid = pid;
      w.mpc = mpc;
      geo::Vec3 off = geo::Vec3::Zero();
      readVec3(wr, "offset_from_dock", off);
      w.offset_in_tauv = dock_offset_in_tauv + off;
      wr.require("threshold_m", w.threshold_m);
      std::string law;
      wr.require("law", law);
      w.law = law == "close_range" ? close_range : parseLawType(wr, "law", law);
      std::string name;
      wr.read("name", name);
      if (auto z = wr.optionalChild("zem")) readZem(*z, w.zem);
      if (auto p = wr.optionalChild("pid")) readPid(*p, w.pid);
      if (auto c = wr.optionalChild("mpc")) readMpc(*c, w.mpc);
      g.waypoints.push_back(w);
    }
  }
  if (Status s = g.validate(); !s) throw ConfigError(m.source() + ": invalid guidance parameters: " + s.message());
  return g;
}

guidance::GuidanceParams loadGuidanceFile(const std::string& file, const geo::Vec3& dock_offset_in_tauv,
                                          LawType close_range) {
  const MapReader m = MapReader::fromFile(file);
  guidance::GuidanceParams g = loadGuidanceParams(m, dock_offset_in_tauv, close_range);
  m.finish();
  return g;
}

}  // namespace mobidock::config
