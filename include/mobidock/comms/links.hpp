// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Models of the four links between the vessels of Dahn et al., "Autonomous Docking
/// between a Mobile Subsea Docking Station and an AUV while in Motion", Sec. IV-B: the
/// acoustic modem (USBL), the optical beacon, the DS-SV tether and the inductive "Subsea USB"
/// (docs/comms.md, "Link models", cites every default). Each link carries opaque frames
/// between two vessels as a fixed-capacity queue per direction that respects the link's bit
/// rate, with seeded loss and delay from its own random stream.
///
/// Availability and quality are functions of the LinkGeometry the caller passes (the world's
/// true positions, the docked flag, the water's turbidity), never read from anywhere else.
/// Time is an argument in [0, kLinkMaxTimeS]; calls must come in non-decreasing time. A time
/// that is not finite, out of that range or before the last accepted one is refused (typed
/// status, counted in LinkFaults) and changes nothing; a geometry whose two ends are not
/// finite makes the link unavailable (counted).
///
/// Real-time safety: Link::send, poll, quality and everything marked noexcept allocate
/// nothing, read no clock and loop at most over the fixed slot count. configure() and the
/// params' validate() are set-up.

#include "mobidock/geo/frames.hpp"
#include "mobidock/protocol/messages.hpp"
#include "mobidock/status.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace mobidock::comms {

enum class LinkKind : std::uint8_t { kAcoustic, kOptical, kTether, kInductive, kCount };
inline constexpr std::size_t kLinkKindCount = static_cast<std::size_t>(LinkKind::kCount);
inline constexpr const char* kLinkKindNames[] = {"acoustic", "optical", "tether", "inductive"};
static_assert(sizeof(kLinkKindNames) / sizeof(kLinkKindNames[0]) == kLinkKindCount, "one name per LinkKind");
constexpr const char* toString(LinkKind k) noexcept { return protocol::nameOf(k, kLinkKindNames); }

/// What a frame carries, in priority order: a link starts the queued frame of the lowest
/// class first (FIFO within a class), and a full queue gives a protocol frame the slot of
/// the newest queued frame of a lower class.
enum class TrafficClass : std::uint8_t { kProtocol, kTelemetry, kBulk, kCount };
inline constexpr std::size_t kTrafficClassCount = static_cast<std::size_t>(TrafficClass::kCount);
inline constexpr const char* kTrafficClassNames[] = {"protocol", "telemetry", "bulk"};
static_assert(sizeof(kTrafficClassNames) / sizeof(kTrafficClassNames[0]) == kTrafficClassCount, "one name per class");
constexpr const char* toString(TrafficClass c) noexcept { return protocol::nameOf(c, kTrafficClassNames); }

/// The largest frame any link carries [bytes]: the EvoLogics S2C burst packet (docs/comms.md).
inline constexpr std::size_t kLinkMaxFrameBytes = 1024;
/// Frames a link holds per direction, queued and in flight together.
inline constexpr std::size_t kLinkSlots = 16;

/// The largest time a link accepts [s]: the wire's message stamp, u32 milliseconds
/// (wire.hpp), reaches 4294967.295 s (49.7 days); a mission clock beyond it cannot be stamped.
inline constexpr double kLinkMaxTimeS = protocol::kMaxStampS;

/// Why a time was refused (Link::checkTime).
enum class LinkTimeCheck : std::uint8_t {
  kOk,
  kNotFinite,   ///< NaN or +-Inf
  kOutOfRange,  ///< below 0 or above kLinkMaxTimeS
  kBackwards,   ///< before the link's last accepted time
  kCount
};
inline constexpr const char* kLinkTimeCheckNames[] = {"ok", "not_finite", "out_of_range", "backwards"};
static_assert(sizeof(kLinkTimeCheckNames) / sizeof(kLinkTimeCheckNames[0]) ==
                  static_cast<std::size_t>(LinkTimeCheck::kCount),
              "one name per LinkTimeCheck");
constexpr const char* toString(LinkTimeCheck c) noexcept { return protocol::nameOf(c, kLinkTimeCheckNames); }

/// kOk for a finite time in [0, kLinkMaxTimeS] not before `last_s`.
constexpr LinkTimeCheck checkLinkTime(double t_s, double last_s) noexcept {
  if (!(t_s == t_s) || t_s - t_s != 0.0) return LinkTimeCheck::kNotFinite;  // NaN, +-Inf
  if (t_s < 0.0 || t_s > kLinkMaxTimeS) return LinkTimeCheck::kOutOfRange;
  if (t_s < last_s) return LinkTimeCheck::kBackwards;
  return LinkTimeCheck::kOk;
}

/// The world as the links see it: the simulator's true geometry, the same object for both
/// ends of a link (a vessel's own estimate would make the two ends disagree about whether the
/// link is up; docs/comms.md, "Link models").
struct LinkGeometry {
  /// Positions in the local ENU frame (geo/frames.hpp, z up) [m], indexed by protocol::Party.
  std::array<geo::Vec3, protocol::kPartyCount> position_local{geo::Vec3::Zero(), geo::Vec3::Zero(), geo::Vec3::Zero()};
  bool docked = false;           ///< the TAUV is latched in the DS (inductive link possible)
  bool tether_connected = true;  ///< the DS-SV tether carries data
  /// Beam attenuation coefficient c of the water at the optical wavelength [1/m]; Petzold's
  /// clear ocean is 0.151, coastal 0.398, turbid harbour 2.19.
  double beam_attenuation_per_m = 0.151;
  /// Acoustic noise above the nominal level the loss figures assume [dB] (>= 0 raises loss).
  double acoustic_noise_excess_db = 0.0;
  /// Links the world blocks now, by kind (an obstacle in the optical beam, a jammed or
  /// shadowed acoustic channel, a cut tether): a blocked link is unavailable, as if out of
  /// range. The trial's outages set it (docs/comms.md, "In the trial").
  std::array<bool, kLinkKindCount> blocked{};
};

/// Acoustic modem (USBL-integrated). Half-duplex; loss grows with range and noise.
struct AcousticParams {
  double range_m = 3000.0;                           ///< beyond it no frame gets through [m]
  double bit_rate_bps = 900.0;                       ///< user bit rate [bit/s]
  double sound_speed_mps = 1500.0;                   ///< propagation delay = distance / this [m/s]
  double modem_latency_s = 0.3;                      ///< per frame: probe, guard and decoding [s]
  double jitter_s = 0.0;                             ///< extra delay, uniform in [0, jitter_s] [s]
  double loss_near = 0.01;                           ///< frame loss probability at zero range [-]
  double loss_at_range = 0.3;                        ///< frame loss probability at range_m [-]
  double loss_per_noise_db = 0.03;                   ///< added loss probability per dB of excess noise [1/dB]
  std::size_t max_frame_bytes = kLinkMaxFrameBytes;  ///< larger frames are refused [bytes]
  bool half_duplex = true;                           ///< neither end sends while it receives
  [[nodiscard]] Status validate(const std::string& prefix = "acoustic.") const;
};

/// Optical beacon: DS above the TAUV, within a range that turbidity shortens.
struct OpticalParams {
  double range_m = 88.0;                       ///< range in water of reference_attenuation_per_m [m]
  double reference_attenuation_per_m = 0.151;  ///< c at which range_m holds [1/m]
  /// Largest angle between the DS-to-TAUV line and straight down [rad]; pi/2: hemisphere.
  double max_off_nadir_rad = 1.5707963267948966;
  double bit_rate_bps = 10.0e6;  ///< [bit/s]
  double latency_s = 1.0e-3;     ///< per frame [s]
  double jitter_s = 0.0;         ///< [s]
  double loss_near = 0.001;      ///< at zero range [-]
  double loss_at_range = 0.05;   ///< at the turbidity-shortened range [-]
  std::size_t max_frame_bytes = kLinkMaxFrameBytes;
  [[nodiscard]] Status validate(const std::string& prefix = "optical.") const;
};

/// The DS-SV tether's data line.
struct TetherParams {
  double bit_rate_bps = 100.0e6;  ///< [bit/s]
  double latency_s = 1.0e-3;      ///< [s]
  double jitter_s = 0.0;          ///< [s]
  double loss = 0.0;              ///< [-]
  std::size_t max_frame_bytes = kLinkMaxFrameBytes;
  [[nodiscard]] Status validate(const std::string& prefix = "tether.") const;
};

/// Inductive data and power coupling (Blue Logic Subsea "USB"), only while docked.
struct InductiveParams {
  double bit_rate_bps = 100.0e6;  ///< [bit/s]
  double latency_s = 1.0e-3;      ///< [s]
  double jitter_s = 0.0;          ///< [s]
  double loss = 0.0;              ///< [-]
  double max_power_w = 2000.0;    ///< power it can transfer to the TAUV [W]
  std::size_t max_frame_bytes = kLinkMaxFrameBytes;
  [[nodiscard]] Status validate(const std::string& prefix = "inductive.") const;
};

/// All four, as config/links.yaml holds them.
struct LinksParams {
  AcousticParams acoustic;
  OpticalParams optical;
  TetherParams tether;
  InductiveParams inductive;
  [[nodiscard]] Status validate() const;
};

/// A link's state for one geometry.
struct LinkQuality {
  bool available = false;
  double bit_rate_bps = 0.0;      ///< [bit/s]
  double latency_s = 0.0;         ///< propagation and fixed latency, no jitter [s]
  double loss_probability = 1.0;  ///< per frame [-]
};

/// Pure functions of the geometry (tests check them against hand computation).
LinkQuality acousticQuality(const AcousticParams& p, double distance_m, double noise_excess_db) noexcept;
/// `ds_above_m`: DS height above the TAUV (z_ds - z_tauv) [m].
LinkQuality opticalQuality(const OpticalParams& p, double distance_m, double ds_above_m,
                           double beam_attenuation_per_m) noexcept;
/// The optical range for a water's beam attenuation [m].
double opticalRangeM(const OpticalParams& p, double beam_attenuation_per_m) noexcept;
LinkQuality tetherQuality(const TetherParams& p, bool connected) noexcept;
LinkQuality inductiveQuality(const InductiveParams& p, bool docked) noexcept;
/// Power the inductive link transfers for a demand [W]: min(demand, max_power_w) while
/// docked, else 0 (a negative or NaN demand: 0).
double inductivePowerW(const InductiveParams& p, bool docked, double demand_w) noexcept;

enum class LinkSendStatus : std::uint8_t {
  kQueued,
  kUnavailable,  ///< the link is down for this geometry
  kNotAnEnd,     ///< `from` is not one of the link's two vessels
  kTooLarge,     ///< frame beyond max_frame_bytes
  kQueueFull,    ///< no slot and nothing of a lower class to give way
  kNotConfigured,
  kBadArgument,    ///< null or empty frame, or a traffic class out of range
  kBadTime,        ///< time not finite or outside [0, kLinkMaxTimeS] (LinkTimeCheck)
  kTimeBackwards,  ///< time before the link's last accepted one
  kCount
};
inline constexpr const char* kLinkSendStatusNames[] = {"queued",       "unavailable", "not_an_end",
                                                       "too_large",    "queue_full",  "not_configured",
                                                       "bad_argument", "bad_time",    "time_backwards"};
static_assert(sizeof(kLinkSendStatusNames) / sizeof(kLinkSendStatusNames[0]) ==
                  static_cast<std::size_t>(LinkSendStatus::kCount),
              "one name per LinkSendStatus");
constexpr const char* toString(LinkSendStatus s) noexcept { return protocol::nameOf(s, kLinkSendStatusNames); }

/// Counters of one direction of a link.
struct LinkCounters {
  std::uint64_t queued_messages = 0;
  std::uint64_t queued_bytes = 0;
  std::uint64_t sent_messages = 0;  ///< transmissions started
  std::uint64_t sent_bytes = 0;
  std::uint64_t delivered_messages = 0;
  std::uint64_t delivered_bytes = 0;
  std::uint64_t lost_messages = 0;       ///< lost to the loss model
  std::uint64_t dropped_messages = 0;    ///< in flight when the link went down
  std::uint64_t evicted_messages = 0;    ///< queued, gave their slot to a protocol frame
  std::uint64_t refused_messages = 0;    ///< send() not kQueued
  std::uint64_t withdrawn_messages = 0;  ///< taken back by the sender before they started
  std::uint64_t collected_messages = 0;  ///< dropped protocol frames the sender took back to resend
};

/// Calls a link refused as a whole (both directions together).
struct LinkFaults {
  std::uint64_t time_not_finite = 0;      ///< send, poll or advance with a NaN or +-Inf time
  std::uint64_t time_out_of_range = 0;    ///< ... below 0 or above kLinkMaxTimeS
  std::uint64_t time_backwards = 0;       ///< ... before the last accepted time
  std::uint64_t geometry_not_finite = 0;  ///< calls whose geometry had a non-finite end position
};

/// A frame as a link hands it over.
struct LinkFrame {
  std::array<std::uint8_t, kLinkMaxFrameBytes> bytes{};
  std::size_t size = 0;
  TrafficClass cls = TrafficClass::kTelemetry;
  double sent_s = 0.0;     ///< when the sender first queued it (kept when re-routed) [s]
  double arrival_s = 0.0;  ///< when it arrived [s]
};

/// One link between vessels `a` and `b` (direction 0: a to b, 1: b to a). It holds its frames
/// (2 x kLinkSlots x about 1 kB, some 34 kB): create it at set-up, on the heap or as a member.
class Link {
 public:
  /// Set-up. `seed` starts this link's own random streams, one per direction (splitmix64 of
  /// the seed, the kind, the pair and the direction, so no two links or directions share one:
  /// traffic one way never changes the other way's losses).
  Status configure(const AcousticParams& p, protocol::Party a, protocol::Party b, std::uint64_t seed);
  Status configure(const OpticalParams& p, protocol::Party a, protocol::Party b, std::uint64_t seed);
  Status configure(const TetherParams& p, protocol::Party a, protocol::Party b, std::uint64_t seed);
  Status configure(const InductiveParams& p, protocol::Party a, protocol::Party b, std::uint64_t seed);

  /// Real-time: the link's state for `g`; unavailable if either end's position is not finite.
  LinkQuality quality(const LinkGeometry& g) const noexcept;
  /// Real-time: the power an inductive link transfers for `demand_w` [W] (inductivePowerW);
  /// 0 for the other kinds.
  double transferPowerW(const LinkGeometry& g, double demand_w) const noexcept;
  /// Real-time: queues `n` bytes from `from` to the other end at time `t_s`; starts it at
  /// once if the transmitter (and, half-duplex, the medium) is free.
  LinkSendStatus send(protocol::Party from, const std::uint8_t* frame, std::size_t n, TrafficClass cls, double t_s,
                      const LinkGeometry& g) noexcept;
  /// Real-time: as send(), for a frame taken from another link (withdraw, collectDropped or
  /// a router's copy): `f.sent_s` is kept, so the receiver sees when it was first sent.
  LinkSendStatus resend(protocol::Party from, const LinkFrame& f, double t_s, const LinkGeometry& g) noexcept;
  /// Real-time: the earliest frame that has arrived at `to` by `t_s`, true if there was one.
  /// False also for a refused time (checkTime says why; faults() counts it).
  bool poll(protocol::Party to, double t_s, const LinkGeometry& g, LinkFrame& out) noexcept;
  /// Real-time: runs the link to `t_s` (starts transmissions; if down, frees telemetry and bulk
  /// frames in flight and keeps protocol ones for the sender's collectDropped). A refused
  /// time changes nothing and is returned.
  LinkTimeCheck advance(double t_s, const LinkGeometry& g) noexcept;
  /// Real-time: what advance would say of `t_s` now.
  LinkTimeCheck checkTime(double t_s) const noexcept { return checkLinkTime(t_s, now_s_); }
  /// Real-time: true if send(from, ..., cls) would find a slot now (a free one, or for a
  /// protocol frame a queued one of a lower class).
  bool canAccept(protocol::Party from, TrafficClass cls) const noexcept;
  /// Real-time: the class of the frame withdraw(from) would return, false if none is queued.
  bool peekQueued(protocol::Party from, TrafficClass& cls) const noexcept;
  /// Real-time: takes back a protocol frame from `from` that the link dropped when it went
  /// down, true if there was one (a router sends it again; docs/comms.md, "Link router").
  bool collectDropped(protocol::Party from, LinkFrame& out) noexcept;
  /// Real-time: takes back the best queued frame from `from` that has not started, true if
  /// there was one (a router moves it to a better link).
  bool withdraw(protocol::Party from, LinkFrame& out) noexcept;
  /// Frames from `from` started but not yet arrived: count and the i-th (0 <= i < count).
  std::size_t inFlightCount(protocol::Party from) const noexcept;
  const LinkFrame* inFlight(protocol::Party from, std::size_t i) const noexcept;
  /// Frames from `from` queued, not started.
  std::size_t queuedCount(protocol::Party from) const noexcept;
  /// Protocol frames from `from` the link dropped when it went down, held for the sender's
  /// collectDropped (already counted in LinkCounters::dropped_messages).
  std::size_t droppedCount(protocol::Party from) const noexcept;

  bool connects(protocol::Party x, protocol::Party y) const noexcept {
    return (x == a_ && y == b_) || (x == b_ && y == a_);
  }
  bool isEnd(protocol::Party x) const noexcept { return x == a_ || x == b_; }
  protocol::Party other(protocol::Party x) const noexcept { return x == a_ ? b_ : a_; }
  LinkKind kind() const noexcept { return kind_; }
  bool configured() const noexcept { return configured_; }
  /// Counters of frames sent by `from`.
  const LinkCounters& counters(protocol::Party from) const noexcept { return counters_[dirFrom(from)]; }
  const LinkFaults& faults() const noexcept { return faults_; }
  /// The last accepted time [s] (0 before any call).
  double now() const noexcept { return now_s_; }

 private:
  /// kDropped: a protocol frame in flight when the link went down, kept for the sender's
  /// collectDropped; a send that finds no free slot may take it (counted as a drop already).
  enum class SlotState : std::uint8_t { kFree, kQueued, kInFlight, kDropped };
  struct Slot {
    LinkFrame frame;
    SlotState state = SlotState::kFree;
    bool lost = false;
    std::uint64_t order = 0;  ///< FIFO within a class
    double queued_s = 0.0;    ///< when it was queued on this link: its earliest start [s]
  };
  struct Direction {
    std::array<Slot, kLinkSlots> slots{};
    double tx_free_s = 0.0;  ///< this end's transmitter is free from [s]
    double rx_busy_s = 0.0;  ///< this end receives (half-duplex: cannot send) until [s]
    std::uint64_t rng = 0;   ///< this direction's own random stream (loss and jitter)
  };
  struct Common {
    double jitter_s = 0.0;
    std::size_t max_frame_bytes = kLinkMaxFrameBytes;
    bool half_duplex = false;
  };

  Status configureCommon(LinkKind kind, const Common& c, protocol::Party a, protocol::Party b, std::uint64_t seed);
  std::size_t dirFrom(protocol::Party from) const noexcept { return from == a_ ? 0 : 1; }
  double uniform(std::size_t dir) noexcept;  ///< [0, 1) from direction `dir`'s stream
  bool geometryFinite(const LinkGeometry& g) const noexcept;
  LinkTimeCheck acceptTime(double t_s) noexcept;  ///< checkTime, counting a refusal in faults_
  LinkSendStatus enqueue(protocol::Party from, const std::uint8_t* frame, std::size_t n, TrafficClass cls,
                         double sent_s, double t_s, const LinkGeometry& g) noexcept;
  /// The slot a frame of `cls` would take (-1: none); `evicts` if it is a queued frame's.
  int freeSlot(const Direction& d, TrafficClass cls, bool& evicts) const noexcept;
  int bestQueued(const Direction& d) const noexcept;
  void startReady(double t_s, const LinkQuality& q) noexcept;

  bool configured_ = false;
  LinkKind kind_ = LinkKind::kAcoustic;
  protocol::Party a_ = protocol::Party::kDs;
  protocol::Party b_ = protocol::Party::kTauv;
  AcousticParams acoustic_{};
  OpticalParams optical_{};
  TetherParams tether_{};
  InductiveParams inductive_{};
  Common common_{};
  std::array<Direction, 2> dirs_{};
  std::array<LinkCounters, 2> counters_{};
  LinkFaults faults_{};
  std::uint64_t next_order_ = 0;
  double now_s_ = 0.0;      ///< the last accepted time [s]
  double up_from_s_ = 0.0;  ///< the link came (back) up at [s]
  bool down_ = false;       ///< down at the last advance
};

/// splitmix64 (Steele, Lea and Flood, OOPSLA 2014): the seed mixer of every link's stream.
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// The six links of a DS, a TAUV and an SV: acoustic for every pair, optical and inductive
/// DS-TAUV, tether DS-SV. The simulator owns one (about 200 kB); each vessel's LinkRouter
/// points into it.
class LinkSet {
 public:
  static constexpr std::size_t kLinks = 6;
  Status configure(const LinksParams& p, std::uint64_t seed);
  Link& link(std::size_t i) noexcept { return links_[i % kLinks]; }
  const Link& link(std::size_t i) const noexcept { return links_[i % kLinks]; }
  /// The links `party` is an end of, written to `out`; returns how many.
  std::size_t linksOf(protocol::Party party, std::array<Link*, kLinks>& out) noexcept;
  /// The link of `kind` between x and y, or nullptr.
  Link* find(LinkKind kind, protocol::Party x, protocol::Party y) noexcept;

 private:
  std::array<Link, kLinks> links_{};
};

}  // namespace mobidock::comms
