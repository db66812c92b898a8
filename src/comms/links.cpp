// SPDX-License-Identifier: Apache-2.0
#include "mobidock/comms/links.hpp"

#include "mobidock/config/range.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace mobidock::comms {

using config::Range;
using protocol::Party;

namespace {

constexpr double kMaxFrameBytesD = static_cast<double>(kLinkMaxFrameBytes);
constexpr double kHalfPi = 1.5707963267948966;

double clamp01(double v) noexcept { return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }

Status lossOrder(const std::string& prefix, double near, double at_range) {
  if (at_range < near) {
    return Status::invalid(prefix + "loss_at_range must be >= " + prefix + "loss_near, got " + formatNumber(at_range) +
                           " < " + formatNumber(near));
  }
  return Status::ok();
}

}  // namespace

Status AcousticParams::validate(const std::string& prefix) const {
  if (Status s = config::requireRanges(
          {{"range_m", range_m, Range::aboveLow(0.0, 1.0e5, "m")},
           {"bit_rate_bps", bit_rate_bps, Range::aboveLow(0.0, 1.0e6, "bit/s")},
           {"sound_speed_mps", sound_speed_mps, Range::closed(1400.0, 1600.0, "m/s")},
           {"modem_latency_s", modem_latency_s, Range::closed(0.0, 60.0, "s")},
           {"jitter_s", jitter_s, Range::closed(0.0, 60.0, "s")},
           {"loss_near", loss_near, Range::closed(0.0, 1.0, "")},
           {"loss_at_range", loss_at_range, Range::closed(0.0, 1.0, "")},
           {"loss_per_noise_db", loss_per_noise_db, Range::closed(0.0, 1.0, "1/dB")},
           {"max_frame_bytes", static_cast<double>(max_frame_bytes), Range::closed(1.0, kMaxFrameBytesD, "bytes")}},
          prefix);
      !s) {
    return s;
  }
  return lossOrder(prefix, loss_near, loss_at_range);
}

Status OpticalParams::validate(const std::string& prefix) const {
  if (Status s = config::requireRanges(
          {{"range_m", range_m, Range::aboveLow(0.0, 1000.0, "m")},
           {"reference_attenuation_per_m", reference_attenuation_per_m, Range::aboveLow(0.0, 100.0, "1/m")},
           {"max_off_nadir_rad", max_off_nadir_rad, Range::aboveLow(0.0, kHalfPi, "rad")},
           {"bit_rate_bps", bit_rate_bps, Range::aboveLow(0.0, 1.0e10, "bit/s")},
           {"latency_s", latency_s, Range::closed(0.0, 10.0, "s")},
           {"jitter_s", jitter_s, Range::closed(0.0, 10.0, "s")},
           {"loss_near", loss_near, Range::closed(0.0, 1.0, "")},
           {"loss_at_range", loss_at_range, Range::closed(0.0, 1.0, "")},
           {"max_frame_bytes", static_cast<double>(max_frame_bytes), Range::closed(1.0, kMaxFrameBytesD, "bytes")}},
          prefix);
      !s) {
    return s;
  }
  return lossOrder(prefix, loss_near, loss_at_range);
}

Status TetherParams::validate(const std::string& prefix) const {
  return config::requireRanges(
      {{"bit_rate_bps", bit_rate_bps, Range::aboveLow(0.0, 1.0e11, "bit/s")},
       {"latency_s", latency_s, Range::closed(0.0, 10.0, "s")},
       {"jitter_s", jitter_s, Range::closed(0.0, 10.0, "s")},
       {"loss", loss, Range::closed(0.0, 1.0, "")},
       {"max_frame_bytes", static_cast<double>(max_frame_bytes), Range::closed(1.0, kMaxFrameBytesD, "bytes")}},
      prefix);
}

Status InductiveParams::validate(const std::string& prefix) const {
  return config::requireRanges(
      {{"bit_rate_bps", bit_rate_bps, Range::aboveLow(0.0, 1.0e11, "bit/s")},
       {"latency_s", latency_s, Range::closed(0.0, 10.0, "s")},
       {"jitter_s", jitter_s, Range::closed(0.0, 10.0, "s")},
       {"loss", loss, Range::closed(0.0, 1.0, "")},
       {"max_power_w", max_power_w, Range::closed(0.0, 1.0e5, "W")},
       {"max_frame_bytes", static_cast<double>(max_frame_bytes), Range::closed(1.0, kMaxFrameBytesD, "bytes")}},
      prefix);
}

Status LinksParams::validate() const {
  if (Status s = acoustic.validate(); !s) return s;
  if (Status s = optical.validate(); !s) return s;
  if (Status s = tether.validate(); !s) return s;
  return inductive.validate();
}

// ---- quality: pure functions of the geometry -------------------------------------------

LinkQuality acousticQuality(const AcousticParams& p, double distance_m, double noise_excess_db) noexcept {
  LinkQuality q;
  if (!std::isfinite(distance_m) || distance_m < 0.0 || distance_m > p.range_m) return q;
  const double noise_db = std::isfinite(noise_excess_db) ? std::max(0.0, noise_excess_db) : 1.0e9;
  const double r = distance_m / p.range_m;
  q.available = true;
  q.bit_rate_bps = p.bit_rate_bps;
  q.latency_s = distance_m / p.sound_speed_mps + p.modem_latency_s;
  q.loss_probability = clamp01(p.loss_near + (p.loss_at_range - p.loss_near) * r * r + p.loss_per_noise_db * noise_db);
  return q;
}

double opticalRangeM(const OpticalParams& p, double beam_attenuation_per_m) noexcept {
  if (!(beam_attenuation_per_m > p.reference_attenuation_per_m)) {
    // Clearer than the reference (or a NaN, which the caller's check turns into "down").
    return std::isnan(beam_attenuation_per_m) ? 0.0 : p.range_m;
  }
  // The link budget spans a fixed number of attenuation lengths: range * c is constant.
  return p.range_m * p.reference_attenuation_per_m / beam_attenuation_per_m;
}

LinkQuality opticalQuality(const OpticalParams& p, double distance_m, double ds_above_m,
                           double beam_attenuation_per_m) noexcept {
  LinkQuality q;
  const double range = opticalRangeM(p, beam_attenuation_per_m);
  if (!std::isfinite(distance_m) || !std::isfinite(ds_above_m) || !(range > 0.0)) return q;
  if (distance_m > range || !(ds_above_m > 0.0)) return q;
  if (ds_above_m < distance_m * std::cos(p.max_off_nadir_rad)) return q;  // outside the cone below the DS
  const double r = distance_m / range;
  q.available = true;
  q.bit_rate_bps = p.bit_rate_bps;
  q.latency_s = p.latency_s;
  q.loss_probability = clamp01(p.loss_near + (p.loss_at_range - p.loss_near) * r * r);
  return q;
}

LinkQuality tetherQuality(const TetherParams& p, bool connected) noexcept {
  LinkQuality q;
  if (!connected) return q;
  q.available = true;
  q.bit_rate_bps = p.bit_rate_bps;
  q.latency_s = p.latency_s;
  q.loss_probability = p.loss;
  return q;
}

LinkQuality inductiveQuality(const InductiveParams& p, bool docked) noexcept {
  LinkQuality q;
  if (!docked) return q;
  q.available = true;
  q.bit_rate_bps = p.bit_rate_bps;
  q.latency_s = p.latency_s;
  q.loss_probability = p.loss;
  return q;
}

double inductivePowerW(const InductiveParams& p, bool docked, double demand_w) noexcept {
  if (!docked || !(demand_w > 0.0)) return 0.0;
  return std::min(demand_w, p.max_power_w);
}

// ---- Link ----------------------------------------------------------------------------------

Status Link::configureCommon(LinkKind kind, const Common& c, Party a, Party b, std::uint64_t seed) {
  configured_ = false;
  const auto ia = static_cast<std::size_t>(a);
  const auto ib = static_cast<std::size_t>(b);
  if (ia >= protocol::kPartyCount || ib >= protocol::kPartyCount || a == b) {
    return Status::invalid("link ends must be two different vessels");
  }
  if (kind == LinkKind::kTether && !((a == Party::kDs && b == Party::kSv) || (a == Party::kSv && b == Party::kDs))) {
    return Status::invalid("tether: only between the DS and the SV");
  }
  if ((kind == LinkKind::kOptical || kind == LinkKind::kInductive) &&
      !((a == Party::kDs && b == Party::kTauv) || (a == Party::kTauv && b == Party::kDs))) {
    return Status::invalid(std::string(toString(kind)) + ": only between the DS and the TAUV");
  }
  kind_ = kind;
  a_ = a;
  b_ = b;
  common_ = c;
  dirs_ = {};
  counters_ = {};
  faults_ = {};
  next_order_ = 0;
  now_s_ = 0.0;
  up_from_s_ = 0.0;
  down_ = false;
  // Own stream per link and direction: the seed mixed with the kind, the (unordered) pair
  // and the direction (0: from the lower-numbered party; a_/b_ order does not matter).
  const std::size_t lo = std::min(ia, ib), hi = std::max(ia, ib);
  for (std::size_t d = 0; d < 2; ++d) {
    const std::size_t from = d == 0 ? ia : ib;
    const std::uint64_t way = from == lo ? 1 : 2;
    std::uint64_t s = seed ^ (0x1000ULL * (static_cast<std::uint64_t>(kind) + 1) + 0x100ULL * lo + 0x10ULL * hi + way) *
                                 0xD1B54A32D192ED03ULL;
    dirs_[d].rng = splitmix64(s);
  }
  configured_ = true;
  return Status::ok();
}

Status Link::configure(const AcousticParams& p, Party a, Party b, std::uint64_t seed) {
  configured_ = false;
  if (Status s = p.validate(); !s) return s;
  acoustic_ = p;
  return configureCommon(LinkKind::kAcoustic, Common{p.jitter_s, p.max_frame_bytes, p.half_duplex}, a, b, seed);
}
Status Link::configure(const OpticalParams& p, Party a, Party b, std::uint64_t seed) {
  configured_ = false;
  if (Status s = p.validate(); !s) return s;
  optical_ = p;
  return configureCommon(LinkKind::kOptical, Common{p.jitter_s, p.max_frame_bytes, false}, a, b, seed);
}
Status Link::configure(const TetherParams& p, Party a, Party b, std::uint64_t seed) {
  configured_ = false;
  if (Status s = p.validate(); !s) return s;
  tether_ = p;
  return configureCommon(LinkKind::kTether, Common{p.jitter_s, p.max_frame_bytes, false}, a, b, seed);
}
Status Link::configure(const InductiveParams& p, Party a, Party b, std::uint64_t seed) {
  configured_ = false;
  if (Status s = p.validate(); !s) return s;
  inductive_ = p;
  return configureCommon(LinkKind::kInductive, Common{p.jitter_s, p.max_frame_bytes, false}, a, b, seed);
}

bool Link::geometryFinite(const LinkGeometry& g) const noexcept {
  return g.position_local[static_cast<std::size_t>(a_)].allFinite() &&
         g.position_local[static_cast<std::size_t>(b_)].allFinite();
}

LinkQuality Link::quality(const LinkGeometry& g) const noexcept {
  // A non-finite end is a broken navigation or simulation: no link, whatever its kind.
  if (!configured_ || !geometryFinite(g)) return LinkQuality{};
  if (g.blocked[static_cast<std::size_t>(kind_) % kLinkKindCount]) return LinkQuality{};
  const geo::Vec3& pa = g.position_local[static_cast<std::size_t>(a_)];
  const geo::Vec3& pb = g.position_local[static_cast<std::size_t>(b_)];
  const double d = (pa - pb).norm();
  switch (kind_) {
    case LinkKind::kAcoustic:
      return acousticQuality(acoustic_, d, g.acoustic_noise_excess_db);
    case LinkKind::kOptical: {
      const double z_ds = g.position_local[static_cast<std::size_t>(Party::kDs)].z();
      const double z_tauv = g.position_local[static_cast<std::size_t>(Party::kTauv)].z();
      return opticalQuality(optical_, d, z_ds - z_tauv, g.beam_attenuation_per_m);
    }
    case LinkKind::kTether:
      return tetherQuality(tether_, g.tether_connected);
    case LinkKind::kInductive:
      return inductiveQuality(inductive_, g.docked);
    default:
      return LinkQuality{};
  }
}

double Link::transferPowerW(const LinkGeometry& g, double demand_w) const noexcept {
  return configured_ && kind_ == LinkKind::kInductive ? inductivePowerW(inductive_, g.docked, demand_w) : 0.0;
}

double Link::uniform(std::size_t dir) noexcept {
  return static_cast<double>(splitmix64(dirs_[dir & 1].rng) >> 11) * 0x1.0p-53;
}

int Link::bestQueued(const Direction& d) const noexcept {
  int best = -1;
  for (std::size_t i = 0; i < kLinkSlots; ++i) {
    const Slot& s = d.slots[i];
    if (s.state != SlotState::kQueued) continue;
    if (best < 0) {
      best = static_cast<int>(i);
      continue;
    }
    const Slot& b = d.slots[static_cast<std::size_t>(best)];
    if (s.frame.cls < b.frame.cls || (s.frame.cls == b.frame.cls && s.order < b.order)) best = static_cast<int>(i);
  }
  return best;
}

void Link::startReady(double t_s, const LinkQuality& q) noexcept {
  // Each pass starts one frame; at most every slot of both directions once.
  for (std::size_t pass = 0; pass < 2 * kLinkSlots; ++pass) {
    int pick_dir = -1, pick_slot = -1;
    double pick_start = 0.0;
    for (std::size_t d = 0; d < 2; ++d) {
      const int i = bestQueued(dirs_[d]);
      if (i < 0) continue;
      const Direction& dir = dirs_[d];
      double start = std::max(dir.tx_free_s, dir.slots[static_cast<std::size_t>(i)].queued_s);
      if (common_.half_duplex) start = std::max(start, dir.rx_busy_s);
      start = std::max(start, up_from_s_);  // nothing starts while the link was down
      if (pick_dir < 0 || start < pick_start) {
        pick_dir = static_cast<int>(d);
        pick_slot = i;
        pick_start = start;
      }
    }
    if (pick_dir < 0 || pick_start > t_s) return;
    Direction& dir = dirs_[static_cast<std::size_t>(pick_dir)];
    Slot& s = dir.slots[static_cast<std::size_t>(pick_slot)];
    const double tx_s = static_cast<double>(s.frame.size) * 8.0 / q.bit_rate_bps;
    const double jitter = common_.jitter_s * uniform(static_cast<std::size_t>(pick_dir));
    const double draw = uniform(static_cast<std::size_t>(pick_dir));
    dir.tx_free_s = pick_start + tx_s;
    s.frame.arrival_s = pick_start + tx_s + q.latency_s + jitter;
    s.lost = draw < q.loss_probability;
    s.state = SlotState::kInFlight;
    if (common_.half_duplex) {
      Direction& rev = dirs_[1 - static_cast<std::size_t>(pick_dir)];
      rev.rx_busy_s = std::max(rev.rx_busy_s, s.frame.arrival_s);
    }
    LinkCounters& c = counters_[static_cast<std::size_t>(pick_dir)];
    ++c.sent_messages;
    c.sent_bytes += s.frame.size;
  }
}

LinkTimeCheck Link::acceptTime(double t_s) noexcept {
  const LinkTimeCheck c = checkTime(t_s);
  switch (c) {
    case LinkTimeCheck::kNotFinite:
      ++faults_.time_not_finite;
      break;
    case LinkTimeCheck::kOutOfRange:
      ++faults_.time_out_of_range;
      break;
    case LinkTimeCheck::kBackwards:
      ++faults_.time_backwards;
      break;
    default:
      break;
  }
  return c;
}

LinkTimeCheck Link::advance(double t_s, const LinkGeometry& g) noexcept {
  if (!configured_) return LinkTimeCheck::kOk;
  if (const LinkTimeCheck c = acceptTime(t_s); c != LinkTimeCheck::kOk) return c;
  now_s_ = t_s;
  if (!geometryFinite(g)) ++faults_.geometry_not_finite;
  const LinkQuality q = quality(g);
  if (!q.available) {
    // Down: what has not arrived by now is lost with the link; queued frames wait. Protocol
    // frames stay for the sender to collect and send again (whoever called first).
    for (std::size_t d = 0; d < 2; ++d) {
      for (Slot& s : dirs_[d].slots) {
        if (s.state == SlotState::kInFlight && s.frame.arrival_s > t_s) {
          s.state = s.frame.cls == TrafficClass::kProtocol ? SlotState::kDropped : SlotState::kFree;
          ++counters_[d].dropped_messages;
        }
      }
      dirs_[d].tx_free_s = std::min(dirs_[d].tx_free_s, t_s);
      dirs_[d].rx_busy_s = std::min(dirs_[d].rx_busy_s, t_s);
    }
    down_ = true;
    return LinkTimeCheck::kOk;
  }
  if (down_) {
    down_ = false;
    up_from_s_ = t_s;
  }
  startReady(t_s, q);
  return LinkTimeCheck::kOk;
}

int Link::freeSlot(const Direction& dir, TrafficClass cls, bool& evicts) const noexcept {
  evicts = false;
  int dropped = -1;
  for (std::size_t i = 0; i < kLinkSlots; ++i) {
    const Slot& s = dir.slots[i];
    if (s.state == SlotState::kFree) return static_cast<int>(i);
    if (s.state == SlotState::kDropped &&
        (dropped < 0 || s.order < dir.slots[static_cast<std::size_t>(dropped)].order)) {
      dropped = static_cast<int>(i);
    }
  }
  if (dropped >= 0) return dropped;  // the oldest dropped frame nobody collected
  if (cls != TrafficClass::kProtocol) return -1;
  // Give way: the newest queued frame of the lowest class yields its slot.
  int pick = -1;
  for (std::size_t i = 0; i < kLinkSlots; ++i) {
    const Slot& s = dir.slots[i];
    if (s.state != SlotState::kQueued || s.frame.cls == TrafficClass::kProtocol) continue;
    const Slot* p = pick < 0 ? nullptr : &dir.slots[static_cast<std::size_t>(pick)];
    if (p == nullptr || s.frame.cls > p->frame.cls || (s.frame.cls == p->frame.cls && s.order > p->order)) {
      pick = static_cast<int>(i);
    }
  }
  evicts = pick >= 0;
  return pick;
}

bool Link::canAccept(Party from, TrafficClass cls) const noexcept {
  if (!configured_ || !isEnd(from)) return false;
  bool evicts = false;
  return freeSlot(dirs_[dirFrom(from)], cls, evicts) >= 0;
}

LinkSendStatus Link::send(Party from, const std::uint8_t* frame, std::size_t n, TrafficClass cls, double t_s,
                          const LinkGeometry& g) noexcept {
  return enqueue(from, frame, n, cls, t_s, t_s, g);
}

LinkSendStatus Link::resend(Party from, const LinkFrame& f, double t_s, const LinkGeometry& g) noexcept {
  const double sent = std::isfinite(f.sent_s) && f.sent_s <= t_s ? f.sent_s : t_s;
  return enqueue(from, f.bytes.data(), f.size, f.cls, sent, t_s, g);
}

LinkSendStatus Link::enqueue(Party from, const std::uint8_t* frame, std::size_t n, TrafficClass cls, double sent_s,
                             double t_s, const LinkGeometry& g) noexcept {
  if (!configured_) return LinkSendStatus::kNotConfigured;
  if (!isEnd(from)) return LinkSendStatus::kNotAnEnd;
  const std::size_t d = dirFrom(from);
  LinkCounters& c = counters_[d];
  switch (advance(t_s, g)) {
    case LinkTimeCheck::kOk:
      break;
    case LinkTimeCheck::kBackwards:
      ++c.refused_messages;
      return LinkSendStatus::kTimeBackwards;
    default:
      ++c.refused_messages;
      return LinkSendStatus::kBadTime;
  }
  if (frame == nullptr || n == 0 || static_cast<std::size_t>(cls) >= kTrafficClassCount) {
    ++c.refused_messages;
    return LinkSendStatus::kBadArgument;
  }
  if (n > common_.max_frame_bytes) {
    ++c.refused_messages;
    return LinkSendStatus::kTooLarge;
  }
  const LinkQuality q = quality(g);
  if (!q.available) {
    ++c.refused_messages;
    return LinkSendStatus::kUnavailable;
  }
  Direction& dir = dirs_[d];
  bool evicts = false;
  const int i = freeSlot(dir, cls, evicts);
  if (i < 0) {
    ++c.refused_messages;
    return LinkSendStatus::kQueueFull;
  }
  if (evicts) ++c.evicted_messages;
  Slot* slot = &dir.slots[static_cast<std::size_t>(i)];
  std::memcpy(slot->frame.bytes.data(), frame, n);
  slot->frame.size = n;
  slot->frame.cls = cls;
  slot->frame.sent_s = sent_s;
  slot->frame.arrival_s = 0.0;
  slot->queued_s = now_s_;
  slot->lost = false;
  slot->order = next_order_++;
  slot->state = SlotState::kQueued;
  ++c.queued_messages;
  c.queued_bytes += n;
  startReady(now_s_, q);
  return LinkSendStatus::kQueued;
}

bool Link::poll(Party to, double t_s, const LinkGeometry& g, LinkFrame& out) noexcept {
  if (!configured_ || !isEnd(to)) return false;
  if (advance(t_s, g) != LinkTimeCheck::kOk) return false;
  const std::size_t d = dirFrom(other(to));
  Direction& dir = dirs_[d];
  LinkCounters& c = counters_[d];
  Slot* first = nullptr;
  for (Slot& s : dir.slots) {
    if (s.state != SlotState::kInFlight || s.frame.arrival_s > now_s_) continue;
    if (s.lost) {
      s.state = SlotState::kFree;
      ++c.lost_messages;
      continue;
    }
    if (first == nullptr || s.frame.arrival_s < first->frame.arrival_s ||
        (s.frame.arrival_s == first->frame.arrival_s && s.order < first->order)) {
      first = &s;
    }
  }
  if (first == nullptr) return false;
  out.size = first->frame.size;
  out.cls = first->frame.cls;
  out.sent_s = first->frame.sent_s;
  out.arrival_s = first->frame.arrival_s;
  std::memcpy(out.bytes.data(), first->frame.bytes.data(), first->frame.size);
  first->state = SlotState::kFree;
  ++c.delivered_messages;
  c.delivered_bytes += out.size;
  return true;
}

bool Link::withdraw(Party from, LinkFrame& out) noexcept {
  if (!configured_ || !isEnd(from)) return false;
  const std::size_t d = dirFrom(from);
  const int i = bestQueued(dirs_[d]);
  if (i < 0) return false;
  Slot& s = dirs_[d].slots[static_cast<std::size_t>(i)];
  out.size = s.frame.size;
  out.cls = s.frame.cls;
  out.sent_s = s.frame.sent_s;
  out.arrival_s = 0.0;
  std::memcpy(out.bytes.data(), s.frame.bytes.data(), s.frame.size);
  s.state = SlotState::kFree;
  ++counters_[d].withdrawn_messages;
  return true;
}

bool Link::peekQueued(Party from, TrafficClass& cls) const noexcept {
  if (!configured_ || !isEnd(from)) return false;
  const Direction& dir = dirs_[dirFrom(from)];
  const int i = bestQueued(dir);
  if (i < 0) return false;
  cls = dir.slots[static_cast<std::size_t>(i)].frame.cls;
  return true;
}

bool Link::collectDropped(Party from, LinkFrame& out) noexcept {
  if (!configured_ || !isEnd(from)) return false;
  const std::size_t d = dirFrom(from);
  Slot* pick = nullptr;
  for (Slot& s : dirs_[d].slots) {
    if (s.state == SlotState::kDropped && (pick == nullptr || s.order < pick->order)) pick = &s;
  }
  if (pick == nullptr) return false;
  out.size = pick->frame.size;
  out.cls = pick->frame.cls;
  out.sent_s = pick->frame.sent_s;
  out.arrival_s = 0.0;
  std::memcpy(out.bytes.data(), pick->frame.bytes.data(), pick->frame.size);
  pick->state = SlotState::kFree;
  ++counters_[d].collected_messages;
  return true;
}

std::size_t Link::inFlightCount(Party from) const noexcept {
  if (!isEnd(from)) return 0;
  std::size_t n = 0;
  for (const Slot& s : dirs_[dirFrom(from)].slots) n += s.state == SlotState::kInFlight ? 1 : 0;
  return n;
}

const LinkFrame* Link::inFlight(Party from, std::size_t i) const noexcept {
  if (!isEnd(from)) return nullptr;
  for (const Slot& s : dirs_[dirFrom(from)].slots) {
    if (s.state != SlotState::kInFlight) continue;
    if (i == 0) return &s.frame;
    --i;
  }
  return nullptr;
}

std::size_t Link::queuedCount(Party from) const noexcept {
  if (!isEnd(from)) return 0;
  std::size_t n = 0;
  for (const Slot& s : dirs_[dirFrom(from)].slots) n += s.state == SlotState::kQueued ? 1 : 0;
  return n;
}

std::size_t Link::droppedCount(Party from) const noexcept {
  if (!isEnd(from)) return 0;
  std::size_t n = 0;
  for (const Slot& s : dirs_[dirFrom(from)].slots) n += s.state == SlotState::kDropped ? 1 : 0;
  return n;
}

// ---- LinkSet -------------------------------------------------------------------------------

Status LinkSet::configure(const LinksParams& p, std::uint64_t seed) {
  if (Status s = p.validate(); !s) return s;
  Status s = links_[0].configure(p.acoustic, Party::kDs, Party::kTauv, seed);
  if (s) s = links_[1].configure(p.optical, Party::kDs, Party::kTauv, seed);
  if (s) s = links_[2].configure(p.inductive, Party::kDs, Party::kTauv, seed);
  if (s) s = links_[3].configure(p.tether, Party::kDs, Party::kSv, seed);
  if (s) s = links_[4].configure(p.acoustic, Party::kDs, Party::kSv, seed);
  if (s) s = links_[5].configure(p.acoustic, Party::kTauv, Party::kSv, seed);
  return s;
}

std::size_t LinkSet::linksOf(Party party, std::array<Link*, kLinks>& out) noexcept {
  std::size_t n = 0;
  for (Link& l : links_) {
    if (l.configured() && l.isEnd(party)) out[n++] = &l;
  }
  return n;
}

Link* LinkSet::find(LinkKind kind, Party x, Party y) noexcept {
  for (Link& l : links_) {
    if (l.configured() && l.kind() == kind && l.connects(x, y)) return &l;
  }
  return nullptr;
}

}  // namespace mobidock::comms
