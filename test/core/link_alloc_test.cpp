// SPDX-License-Identifier: Apache-2.0
// Link::send/poll and LinkRouter::send/poll allocate nothing: a counting global operator new
// (counting_new.hpp) around a run that crosses every link switch, with loss, priority
// eviction, rerouting and duplicate drops; with the TAUV's telemetry and the SV's USBL fixes
// (measurement frames, decoded by decodeMeasurementFrame in LinkRouter::poll) among them.
#include "link_fixtures.hpp"
#include "measurement_fixtures.hpp"

#include <gtest/gtest.h>

#include "counting_new.hpp"  // the counting operator new of this executable

namespace mobidock::comms {
namespace {

using namespace test;
using protocol::Party;

TEST(LinkAlloc, CounterSeesAnAllocation) {  // the hook works, so a 0 below means something
  g_allocations = 0;
  g_counting = true;
  auto p = std::make_unique<int>(3);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 1);
  EXPECT_EQ(*p, 3);
}

TEST(LinkAlloc, RouterAndLinkSendPollAllocateNothing) {
  auto fleet = Fleet::make(LinksParams{});  // default loss, so lost frames are exercised too
  ASSERT_TRUE(fleet);
  auto buf = std::make_unique<std::array<std::uint8_t, kMaxFrameBytes>>();
  auto f = std::make_unique<RoutedFrame>();
  auto lf = std::make_unique<LinkFrame>();
  long delivered = 0, measurements = 0;
  // The TAUV's frames (heartbeats and telemetry) share one counter to the DS, so neither
  // stream makes the other stale in the DS's replay window.
  std::uint32_t tauv_counter = 0, sv_counter = 0;
  const estimation::Measurement telemetry = sampleTelemetry(), fix = sampleFix();
  Message hb;
  hb.header.sender = Party::kTauv;
  hb.body = protocol::Heartbeat{};
  const auto countMeasurement = [&] { measurements += isMeasurementFrame(f->bytes.data(), f->size) ? 1 : 0; };
  g_allocations = 0;
  g_counting = true;
  std::uint32_t seq = 1;
  for (int step = 0; step < 4000; ++step) {
    const double t = 0.05 * step;
    // The DS closes from 200 m to docked and goes out again (optical at 88 m, inductive docked).
    const int phase = step % 2000;
    const double d = phase < 1000 ? 200.0 - 0.2 * phase : 0.2 * (phase - 1000);
    const LinkGeometry g = verticalGeometry(std::max(d, 0.1), phase >= 990 && phase < 1010);
    for (Party from : {Party::kDs, Party::kTauv}) {
      const Party to = from == Party::kDs ? Party::kTauv : Party::kDs;
      std::size_t n = 0;
      if (from == Party::kDs) {
        n = sealHeartbeat(fleet->wireOf(from), from, seq++, buf->data());
      } else if (step % 2 == 0) {
        hb.header.seq = seq++;
        n = encodeFrame(hb, to, ++tauv_counter, 9, keyBytes(0), buf->data(), buf->size()).bytes;
      } else {
        n = encodeMeasurementFrame(telemetry, from, to, ++tauv_counter, 9, keyBytes(0), buf->data(), buf->size()).bytes;
      }
      const TrafficClass cls = step % 7 == 0 ? TrafficClass::kProtocol : TrafficClass::kTelemetry;
      (void)fleet->of(from).send(to, buf->data(), n, cls, t, g);
      (void)fleet->of(from).telemetryRateHz(to, g);
      while (fleet->of(to).poll(t, g, *f)) {
        ++delivered;
        countMeasurement();
      }
    }
    {  // the SV's USBL fix of the TAUV to the DS
      const std::size_t n =
          encodeMeasurementFrame(fix, Party::kSv, Party::kDs, ++sv_counter, 9, keyBytes(0), buf->data(), buf->size())
              .bytes;
      (void)fleet->of(Party::kSv).send(Party::kDs, buf->data(), n, TrafficClass::kTelemetry, t, g);
      while (fleet->of(Party::kDs).poll(t, g, *f)) {
        ++delivered;
        countMeasurement();
      }
    }
    const std::size_t n = sealHeartbeat(fleet->wireOf(Party::kDs), Party::kDs, seq++, buf->data(), Party::kSv);
    (void)fleet->of(Party::kDs).send(Party::kSv, buf->data(), n, TrafficClass::kTelemetry, t, g);
    while (fleet->of(Party::kSv).poll(t, g, *f)) ++delivered;
    Link& acoustic = fleet->links.link(5);
    (void)acoustic.send(Party::kSv, buf->data(), n, TrafficClass::kBulk, t, g);
    (void)acoustic.poll(Party::kTauv, t, g, *lf);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(delivered, 4000);
  EXPECT_GT(measurements, 2000);  // telemetry and fixes were decoded, not only heartbeats
  EXPECT_EQ(fleet->of(Party::kDs).stats().rejected, 0u);
  EXPECT_GT(fleet->of(Party::kDs).stats().rerouted + fleet->of(Party::kDs).stats().resent, 0u);
}

}  // namespace
}  // namespace mobidock::comms
