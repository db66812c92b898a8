// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared by the measurement-frame tests, the fuzz seeds and the allocation test: a telemetry
// (the TAUV's navigation) and an SV USBL fix with every field set and in range.
#include "mobidock/comms/measurement_wire.hpp"
#include "mobidock/geo/frames.hpp"

namespace mobidock::comms::test {

inline estimation::Measurement sampleTelemetry() {
  estimation::Measurement m;
  m.kind = estimation::MeasurementKind::kTelemetry;
  m.t_valid_s = 123.4567;
  m.geodetic = {53.50012345678, 8.10098765432, -20.12345};
  m.pose.orientation = geo::quatFromRpy(0.01, -0.02, 1.2345);
  m.velocity = geo::Vec3(0.51234, -0.02049, 0.0031);
  m.position_sigma_m = 0.5;
  m.velocity_sigma_mps = 0.02;
  m.angle_sigma_rad = 0.005;
  return m;
}

inline estimation::Measurement sampleFix() {
  estimation::Measurement m;
  m.kind = estimation::MeasurementKind::kUsblGeographic;
  m.t_valid_s = 5.0;
  m.geodetic = {-33.9, 151.2, -35.0};
  m.position_sigma_m = 15.5;
  return m;
}

}  // namespace mobidock::comms::test
