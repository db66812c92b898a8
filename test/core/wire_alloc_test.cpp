// SPDX-License-Identifier: Apache-2.0
// seal, open, encodeFrame and decodeFrame allocate nothing: a counting global operator new
// (the pattern of protocol_alloc_test.cpp) around every message type, valid and corrupt, and
// the measurement frames' encoder and decoder on both key paths.
// libsodium's HMAC keeps its state on the stack (crypto_auth_hmacsha512256_state).
#include "measurement_fixtures.hpp"
#include "mobidock/comms/measurement_wire.hpp"
#include "wire_fixtures.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include "counting_new.hpp"  // the counting operator new of this executable

namespace mobidock::comms {
namespace {

using namespace test;

TEST(WireAlloc, CounterSeesAnAllocation) {  // the hook works, so a 0 below means something
  g_allocations = 0;
  g_counting = true;
  auto p = std::make_unique<int>(3);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 1);
  EXPECT_EQ(*p, 3);
}

TEST(WireAlloc, SealOpenEncodeDecodeAllocateNothing) {
  auto tx = std::make_unique<std::array<WireEndpoint, protocol::kPartyCount>>();
  auto rx = std::make_unique<WireEndpoint>();
  for (std::size_t i = 0; i < protocol::kPartyCount; ++i) {
    ASSERT_TRUE((*tx)[i].configure(params(static_cast<Party>(i))));
  }
  WireParams listener = params(Party::kSv);
  ASSERT_TRUE(rx->configure(listener));
  const auto samples = allSamples();
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  const WireKey key{9, keyBytes(0)};
  long accepted = 0, rejected = 0;
  g_allocations = 0;
  g_counting = true;
  for (int round = 0; round < 50; ++round) {
    for (const Message& m : samples) {
      const Party to = m.header.sender == Party::kSv ? Party::kDs : Party::kSv;
      const WireResult s = (*tx)[static_cast<std::size_t>(m.header.sender)].seal(m, to, buf.data(), buf.size());
      Message out;
      if (m.header.sender != Party::kSv) accepted += rx->open(buf.data(), s.bytes, out).ok() ? 1 : 0;
      accepted += decodeFrame(buf.data(), s.bytes, &key, 1, to, out).ok() ? 1 : 0;
      buf[s.bytes / 2] ^= 0x10;
      rejected += decodeFrame(buf.data(), s.bytes, &key, 1, to, out).ok() ? 0 : 1;
      rejected += rx->open(buf.data(), s.bytes - 1, out).ok() ? 0 : 1;
      std::array<std::uint8_t, kMaxFrameBytes> payload{};
      (void)encodePayload(m, payload.data(), payload.size());
    }
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(accepted, 50 * 15);
  EXPECT_EQ(rejected, 2 * 50 * 15);
}

// The measurement frames, stateless and with the precomputed key state, in both directions.
TEST(WireAlloc, MeasurementFramesAllocateNothingOnEitherKeyPath) {
  const WireKey key{9, keyBytes(0)};
  WireKeyState state;
  makeKeyState(key.key, state);
  const estimation::Measurement tel = sampleTelemetry(), fix = sampleFix();
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  estimation::Measurement out;
  Party sender = Party::kCount;
  long accepted = 0, rejected = 0;
  g_allocations = 0;
  g_counting = true;
  for (std::uint32_t c = 1; c <= 200; ++c) {
    const bool telemetry = c % 2 == 0;
    const Party from = telemetry ? Party::kTauv : Party::kSv;
    const estimation::Measurement& m = telemetry ? tel : fix;
    const WireResult s = c % 4 < 2 ? encodeMeasurementFrame(m, from, Party::kDs, c, 9, state, buf.data(), buf.size())
                                   : encodeMeasurementFrame(m, from, Party::kDs, c, 9, key.key, buf.data(), buf.size());
    accepted += decodeMeasurementFrame(buf.data(), s.bytes, &key, &state, 1, Party::kDs, out, sender).ok() ? 1 : 0;
    accepted += decodeMeasurementFrame(buf.data(), s.bytes, &key, 1, Party::kDs, out, sender).ok() ? 1 : 0;
    buf[s.bytes / 2] ^= 0x10;
    rejected += decodeMeasurementFrame(buf.data(), s.bytes, &key, &state, 1, Party::kDs, out, sender).ok() ? 0 : 1;
    rejected += decodeMeasurementFrame(buf.data(), s.bytes, &key, 1, Party::kDs, out, sender).ok() ? 0 : 1;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(accepted, 2 * 200);
  EXPECT_EQ(rejected, 2 * 200);
}

}  // namespace
}  // namespace mobidock::comms
