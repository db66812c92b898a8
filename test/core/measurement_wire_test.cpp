// SPDX-License-Identifier: Apache-2.0
// The measurement frames (include/mobidock/comms/measurement_wire.hpp): the TAUV's telemetry
// (0x40) and the SV's USBL fix (0x41).
#include "measurement_fixtures.hpp"
#include "wire_fixtures.hpp"

#include <gtest/gtest.h>

#include <array>
#include <tuple>

namespace mobidock::comms {
namespace {

using protocol::Party;

// The measurement frames (comms/measurement_wire.hpp): a round trip within half a step of each
// field's resolution, every single-bit flip rejected, and neither decoder reads the other's.
TEST(MeasurementWire, TelemetryRoundTripFlipsAndTypes) {
  WireKeyBytes key{};
  key.fill(0x11);
  const WireKey keys[] = {{7, key}};
  estimation::Measurement m;
  m.kind = estimation::MeasurementKind::kTelemetry;
  m.t_valid_s = 123.4567;
  m.geodetic = {53.50012345678, 8.10098765432, -20.12345};
  m.pose.orientation = geo::quatFromRpy(0.01, -0.02, 1.2345);
  m.velocity = geo::Vec3(0.51234, -0.02049, 0.0031);
  m.position_sigma_m = 0.5;
  m.velocity_sigma_mps = 0.02;
  m.angle_sigma_rad = 0.005;
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  const WireResult w = encodeMeasurementFrame(m, Party::kTauv, Party::kDs, 9, 7, key, buf.data(), buf.size());
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(w.bytes, 64u);
  estimation::Measurement d;
  Party sender = Party::kCount;
  ASSERT_TRUE(decodeMeasurementFrame(buf.data(), w.bytes, keys, 1, Party::kDs, d, sender).ok());
  EXPECT_EQ(sender, Party::kTauv);
  EXPECT_NEAR(d.t_valid_s, m.t_valid_s, 0.5e-3 + 1e-12);
  EXPECT_NEAR(d.geodetic.latitude_deg, m.geodetic.latitude_deg, 0.5e-7 + 1e-12);
  EXPECT_NEAR(d.geodetic.longitude_deg, m.geodetic.longitude_deg, 0.5e-7 + 1e-12);
  EXPECT_NEAR(d.geodetic.altitude_m, m.geodetic.altitude_m, 0.5e-3 + 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(d.velocity[i], m.velocity[i], 0.5e-3 + 1e-12);
  EXPECT_LT(d.pose.orientation.angularDistance(m.pose.orientation), 1e-4);  // 4 components at 1/32767
  EXPECT_EQ(d.position_sigma_m, 0.5);
  EXPECT_EQ(d.velocity_sigma_mps, 0.02);
  EXPECT_NEAR(d.angle_sigma_rad, 0.005, 1e-12);
  EXPECT_EQ(decodeMeasurementFrame(buf.data(), w.bytes, keys, 1, Party::kSv, d, sender).status,
            WireStatus::kWrongRecipient);
  protocol::Message msg;
  EXPECT_EQ(decodeFrame(buf.data(), w.bytes, keys, 1, Party::kDs, msg).status, WireStatus::kBadType);
  int accepted = 0;
  for (std::size_t bit = 0; bit < 8 * w.bytes; ++bit) {
    auto f = buf;
    f[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    accepted += decodeMeasurementFrame(f.data(), w.bytes, keys, 1, Party::kDs, d, sender).ok();
  }
  EXPECT_EQ(accepted, 0);
  // The SV's fix: 46 bytes; a protocol frame is not one.
  estimation::Measurement fix;
  fix.kind = estimation::MeasurementKind::kUsblGeographic;
  fix.t_valid_s = 5.0;
  fix.geodetic = {-33.9, 151.2, -35.0};
  fix.position_sigma_m = 15.5;
  const WireResult wf = encodeMeasurementFrame(fix, Party::kSv, Party::kDs, 1, 7, key, buf.data(), buf.size());
  ASSERT_TRUE(wf.ok());
  EXPECT_EQ(wf.bytes, 46u);
  ASSERT_TRUE(decodeMeasurementFrame(buf.data(), wf.bytes, keys, 1, Party::kDs, d, sender).ok());
  EXPECT_EQ(d.kind, estimation::MeasurementKind::kUsblGeographic);
  EXPECT_EQ(d.position_sigma_m, 15.5);
  EXPECT_EQ(encodeMeasurementFrame(fix, Party::kSv, Party::kSv, 1, 7, key, buf.data(), buf.size()).field,
            WireField::kRecipient);
  fix.geodetic.latitude_deg = 91.0;
  EXPECT_EQ(encodeMeasurementFrame(fix, Party::kSv, Party::kDs, 1, 7, key, buf.data(), buf.size()).field,
            WireField::kFixLatitude);
}

// A kind belongs to one sender: telemetry is the TAUV's own navigation, a USBL fix the SV's.
// Another vessel's key-holding software cannot pass one off as the other (docs/comms.md).
TEST(MeasurementWire, KindIsTiedToItsSender) {
  const WireKey keys[] = {{9, test::keyBytes(0)}};
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  const estimation::Measurement tel = test::sampleTelemetry(), fix = test::sampleFix();
  WireResult w = encodeMeasurementFrame(tel, Party::kSv, Party::kDs, 1, 9, keys[0].key, buf.data(), buf.size());
  EXPECT_EQ(w.status, WireStatus::kBadField);
  EXPECT_EQ(w.field, WireField::kSender);
  w = encodeMeasurementFrame(fix, Party::kTauv, Party::kDs, 1, 9, keys[0].key, buf.data(), buf.size());
  EXPECT_EQ(w.status, WireStatus::kBadField);
  EXPECT_EQ(w.field, WireField::kSender);
  w = encodeMeasurementFrame(fix, Party::kDs, Party::kTauv, 1, 9, keys[0].key, buf.data(), buf.size());
  EXPECT_EQ(w.field, WireField::kSender);
  // Authentic frames (re-tagged with the key) whose sender byte (offset 3) is not the kind's.
  estimation::Measurement d;
  Party sender = Party::kCount;
  for (const auto& [m, from, other] :
       {std::tuple{tel, Party::kTauv, Party::kSv}, std::tuple{fix, Party::kSv, Party::kTauv}}) {
    w = encodeMeasurementFrame(m, from, Party::kDs, 5, 9, keys[0].key, buf.data(), buf.size());
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(decodeMeasurementFrame(buf.data(), w.bytes, keys, 1, Party::kDs, d, sender).ok());
    EXPECT_EQ(sender, from);
    buf[3] = static_cast<std::uint8_t>(other);
    test::retag(buf.data(), w.bytes, keys[0].key);
    const WireResult r = decodeMeasurementFrame(buf.data(), w.bytes, keys, 1, Party::kDs, d, sender);
    EXPECT_EQ(r.status, WireStatus::kBadField);
    EXPECT_EQ(r.field, WireField::kSender);
    EXPECT_EQ(r.counter, 5u);
    EXPECT_EQ(sender, from);  // untouched on failure
  }
}

}  // namespace
}  // namespace mobidock::comms
