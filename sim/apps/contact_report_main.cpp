// SPDX-License-Identifier: Apache-2.0
// mobidock_contact_report: reruns generated campaign cases (docs/campaign.md) through
// sim::Trial and, for each that ends in collision, says where and how the hulls met, from the
// true states at the control step before the contact: the DS box face and the TAUV hull part
// (guidance::hullClearance), who did the closing along the contact normal, the hold, wayline,
// weight and dominant law, and the clearance the guidance estimated (the safety envelope's).
// One CSV line per case on stdout. A diagnostic tool, not part of the suite.
#include "mobidock/guidance/safety_envelope.hpp"
#include "mobidock/sim/campaign.hpp"
#include "mobidock/sim/scenario.hpp"
#include "mobidock/sim/scenario_generator.hpp"
#include "mobidock/sim/trial.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

using namespace mobidock;

const char* face(const geo::Vec3& q, const geo::Vec3& e) {
  const double t = 1e-6;
  if (q.z() <= -e.z() + t) return "bottom";
  if (q.z() >= e.z() - t) return "top";
  if (std::abs(q.y()) >= e.y() - t) return "side";
  if (q.x() >= e.x() - t) return "front";
  if (q.x() <= -e.x() + t) return "back";
  return "inside";
}

int usage() {
  std::fprintf(stderr,
               "usage: mobidock_contact_report [--base-seed N] [--guidance FILE] INDEX...\n"
               "  reruns the given campaign cases; --guidance replaces the guidance file (e.g. one with\n"
               "  envelope.keep_clear_enabled: false). CSV on stdout. Exit 2 on bad usage.\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t base = 1;
  std::string gfile;
  std::vector<std::uint64_t> ids;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--base-seed" && i + 1 < argc) base = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--guidance" && i + 1 < argc) gfile = argv[++i];
    else if (!a.empty() && a.find_first_not_of("0123456789") == std::string::npos) ids.push_back(std::strtoull(a.c_str(), nullptr, 10));
    else return usage();
  }
  if (ids.empty()) return usage();
  std::printf(
      "index,law,outcome,contact_speed_mps,t_s,ds_face,tauv_part,axis_param,normal_z,clearance_m,ds_closing_mps,"
      "tauv_closing_mps,hold,holds_last_60,wayline,weight,dominant_law,envelope,keep_clear,rudder_deg,current_mps,"
      "tauv_rms_m,est_clearance_m,est_hull_closing_mps,est_hull_limit_mps\n");
  for (const std::uint64_t i : ids) {
    try {
      if (!sim::isValidCase(base, i, 0.3)) {
        std::printf("%llu,invalid case\n", static_cast<unsigned long long>(i));
        continue;
      }
      const std::uint64_t seed = sim::caseSeed(base, i);
      sim::Scenario sc = sim::parseScenario(sim::generateValidScenario(seed, {}), "case.yaml");
      if (!gfile.empty()) sc.guidance_file = gfile;
      sim::TrialOptions to;
      to.seed = seed;
      sim::Trial tr(sc, to);
      sim::TrialSample pre, at;  // the step before the end, and the last
      int holds = 0, n = 0;
      std::vector<bool> held(60, false);
      tr.run([&](const sim::TrialSample& s) {
        pre = at;
        at = s;
        const bool h = s.hold != sim::DsHold::kNone;
        holds += static_cast<int>(h) - static_cast<int>(held[n % 60]);
        held[n++ % 60] = h;
      });
      const sim::TrialResult& r = tr.result();
      if (r.outcome != sim::Outcome::kCollision) {
        std::printf("%llu,%s,%s,%.3f,%.1f\n", static_cast<unsigned long long>(i), r.guidance.c_str(), sim::toString(r.outcome),
                    r.contact_speed_mps, r.sim_time_s);
        continue;
      }
      const guidance::HullGeometry g;  // the shipped URDFs' hulls
      const guidance::HullClearance hc = guidance::hullClearance(g, pre.ds.pose, pre.tauv.pose);
      const double ds_close = -pre.ds.pointVelocity(hc.ds_point_in_ds).dot(hc.normal);
      const double tv_close = pre.tauv.pointVelocity(hc.tauv_point_in_tauv).dot(hc.normal);
      const char* part = hc.axis_param < 0.2 ? "nose" : hc.axis_param > 0.8 ? "tail" : "mid";
      const auto& e = pre.guidance.envelope;
      std::printf("%llu,%s,%s,%.3f,%.1f,%s,%s,%.2f,%.2f,%.3f,%.3f,%.3f,%s,%d,%d,%.2f,%s,%s,%d,%.1f,%.2f,%.2f,%.3f,%.3f,%.3f\n",
                  static_cast<unsigned long long>(i), r.guidance.c_str(), sim::toString(r.outcome), r.contact_speed_mps, r.sim_time_s,
                  face(hc.ds_point_in_ds, g.ds_box_half_extents_m), part, hc.axis_param, hc.normal.z(), hc.clearance_m, ds_close,
                  tv_close, sim::toString(pre.hold), holds, pre.guidance.active_wayline, pre.guidance.weight,
                  guidance::toString(pre.guidance.dominant_law), guidance::toString(e.status), e.keep_clear_active ? 1 : 0,
                  geo::radToDeg(sc.tauv.rudder_rad), sc.current.velocity(at.t_s).norm(), r.tauv_abs_rms_m, e.clearance_m,
                  e.hull_closing_mps, e.hull_limit_mps);
    } catch (const std::exception& ex) {
      std::printf("%llu,error,\"%s\"\n", static_cast<unsigned long long>(i), ex.what());
    }
    std::fflush(stdout);
  }
  return 0;
}
