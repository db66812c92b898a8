// SPDX-License-Identifier: Apache-2.0
// Links mobidock::core from an installed prefix and runs one guidance step.
#include <mobidock/geo/geodetic.hpp>
#include <mobidock/guidance/wayline_guidance.hpp>

#include <cstdio>

int main() {
  using namespace mobidock;
  guidance::WaylineGuidance g;
  if (Status s = g.configure(guidance::GuidanceParams::paperDefault(geo::Vec3(0, 0, 0.6))); !s) {
    std::printf("configure failed: %s\n", s.message().c_str());
    return 1;
  }
  geo::KinematicState ds, tauv;
  ds.pose.position = geo::Vec3(-20, 15, 15);
  tauv.twist.linear = geo::Vec3(0.5, 0, 0);
  const guidance::GuidanceOutput out = g.step(ds, tauv, 0.1);
  const geo::LocalTangentPlane ltp({53.1, 8.8, 0.0});
  const geo::Vec3 p = ltp.toLocal(ltp.toGeodetic(geo::Vec3(100, 200, -20)));
  const bool ok = out.status == guidance::StepStatus::kOk && out.command.isFinite() &&
                  (p - geo::Vec3(100, 200, -20)).norm() < 1e-6;
  std::printf("consumer: guidance status %s, |a| = %.3f m/s^2, geodetic round trip %s\n",
              guidance::toString(out.status), out.command.linear_acc.norm(), ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
