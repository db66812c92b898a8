// SPDX-License-Identifier: Apache-2.0
#include "mobidock/onboard/sv_onboard.hpp"

#include "mobidock/config/range.hpp"
#include "mobidock/planning/trajectory_message.hpp"

// Boost 1.74's Boost.Geometry includes one of Boost's own deprecated headers (see
// src/planning/geometry.hpp).
#ifndef BOOST_ALLOW_DEPRECATED_HEADERS
#define BOOST_ALLOW_DEPRECATED_HEADERS
#endif
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace mobidock::onboard {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;

struct SvOnboard::Geometry {
  /// A polygon's axis-aligned bounding box and its vertex count (the work of an exact test).
  struct Box {
    double min_x, min_y, max_x, max_y;
    std::uint32_t vertices;
  };
  /// A no-go polygon with its box, in one element so that neither can be read without the other.
  struct Area {
    BPolygon polygon;
    Box box;
  };
  std::vector<Area> no_go;
};

namespace {

using protocol::MsgType;
using protocol::Reason;
using protocol::State;

bool finite(double v) noexcept { return std::isfinite(v); }

protocol::Verdict machineVerdict(SvPolicy p) noexcept {
  // Only a plain deny is left to the machine (it goes out at once, in any lifecycle state);
  // everything else is held and decided in step().
  return p == SvPolicy::kDeny ? protocol::Verdict::kDeny : protocol::Verdict::kAsk;
}

}  // namespace

SvOnboard::SvOnboard() : geometry_(std::make_unique<Geometry>()) {}
SvOnboard::~SvOnboard() = default;
SvOnboard::SvOnboard(SvOnboard&&) noexcept = default;
SvOnboard& SvOnboard::operator=(SvOnboard&&) noexcept = default;

Status SvOnboardParams::validate() const {
  using config::Range;
  if (Status s = config::requireRanges({
          {"tether_length_m", tether_length_m, Range::aboveLow(0.0, 100000.0, "m")},
          {"site_x_m", site_x_m, Range::closed(-1e7, 1e7, "m")},
          {"site_y_m", site_y_m, Range::closed(-1e7, 1e7, "m")},
          {"site_radius_m", site_radius_m, Range::aboveLow(0.0, 1e7, "m")},
          {"check_step_m", check_step_m, Range::aboveLow(0.0, 10000.0, "m")},
          {"navigation_timeout_s", navigation_timeout_s, Range::aboveLow(0.0, 3600.0, "s")},
      });
      !s)
    return s;
  if (no_go.size() > kMaxNoGoPolygons)
    return Status::invalid("no_go has " + std::to_string(no_go.size()) + " polygons, at most " +
                           std::to_string(kMaxNoGoPolygons));
  for (std::size_t i = 0; i < no_go.size(); ++i) {
    if (Status s = no_go[i].validate(static_cast<int>(i)); !s) return s;
    if (no_go[i].vertices_in_local.size() > kMaxNoGoVertices)
      return Status::invalid("no_go[" + std::to_string(i) + "] has more than " + std::to_string(kMaxNoGoVertices) +
                             " vertices");
  }
  const struct {
    const char* name;
    const SvPolicyRule& rule;
  } rules[] = {{"docking_request", docking_request},
               {"modalities", modalities},
               {"accept", accept},
               {"trajectory", trajectory},
               {"trajectory_ack", trajectory_ack}};
  for (const auto& r : rules) {
    if (r.rule.policy >= SvPolicy::kCount) return Status::invalid(std::string(r.name) + ".policy is unknown");
    if (r.rule.policy == SvPolicy::kDeny &&
        (r.rule.deny_reason == Reason::kNone || r.rule.deny_reason >= Reason::kCount))
      return Status::invalid(std::string(r.name) + ".deny_reason must name a reason when the policy is deny");
  }
  if (modalities.policy == SvPolicy::kCheck || accept.policy == SvPolicy::kCheck ||
      trajectory_ack.policy == SvPolicy::kCheck)
    return Status::invalid("check is a policy for docking_request and trajectory only");
  if (Status s = protocol.validate(); !s) return Status::invalid("protocol." + s.message());
  return Status::ok();
}

bool SvOnboard::navFresh(double t_s) const noexcept {
  return has_nav_ && t_s - nav_t_s_ <= params_.navigation_timeout_s;
}

const SvPolicyRule& SvOnboard::rule(MsgType t) const noexcept {
  switch (t) {
    case MsgType::kDockingRequest:
      return params_.docking_request;
    case MsgType::kModalities:
      return params_.modalities;
    case MsgType::kAccept:
      return params_.accept;
    case MsgType::kTrajectory:
      return params_.trajectory;
    default:
      return params_.trajectory_ack;
  }
}

Status SvOnboard::configure(const SvOnboardParams& p) {
  const lifecycle::State ls = lifecycle_.state();
  if (ls == lifecycle::State::kConnected || ls == lifecycle::State::kPaused || ls == lifecycle::State::kRunning)
    return Status(StatusCode::kIllegalTransition, std::string("configure refused in lifecycle state '") +
                                                      lifecycle::toString(ls) + "': disconnect first");
  if (!geometry_) geometry_ = std::make_unique<Geometry>();  // moved from
  if (Status s = p.validate(); !s) return s;
  protocol::ProtocolParams pp = p.protocol;
  pp.sv.tether_length_m = p.tether_length_m;
  pp.sv.site_radius_m = p.site_radius_m;
  pp.sv_rules = {};
  const MsgType types[] = {MsgType::kDockingRequest, MsgType::kModalities, MsgType::kAccept, MsgType::kTrajectory,
                           MsgType::kTrajectoryAck};
  params_ = p;  // rule() reads params_
  for (MsgType t : types) {
    protocol::SvRule& r = pp.sv_rules[static_cast<std::size_t>(t)];
    r.verdict = machineVerdict(rule(t).policy);
    r.deny_reason = rule(t).deny_reason;
  }
  if (Status s = machine_.configure(protocol::Party::kSv, pp); !s) return s;
  params_.protocol = pp;
  geometry_->no_go.clear();
  for (const planning::NoGoPolygon& poly : p.no_go) {
    BPolygon b;
    std::size_t n = poly.vertices_in_local.size();
    if (n > 1 && poly.vertices_in_local.front() == poly.vertices_in_local.back()) --n;
    Geometry::Box box{poly.vertices_in_local[0].x(), poly.vertices_in_local[0].y(), poly.vertices_in_local[0].x(),
                      poly.vertices_in_local[0].y(), static_cast<std::uint32_t>(n)};
    for (std::size_t i = 0; i < n; ++i) {
      const double x = poly.vertices_in_local[i].x();
      const double y = poly.vertices_in_local[i].y();
      bg::append(b.outer(), BPoint(x, y));
      box.min_x = std::min(box.min_x, x);
      box.min_y = std::min(box.min_y, y);
      box.max_x = std::max(box.max_x, x);
      box.max_y = std::max(box.max_y, y);
    }
    bg::correct(b);
    geometry_->no_go.push_back(Geometry::Area{std::move(b), box});
  }
  job_active_ = false;
  has_nav_ = false;
  question_seq_ = 0;
  question_for_nav_ = false;
  approval_attempt_ = 0;
  question_ = false;
  out_ = SvOutputs();
  if (Status s = lifecycle_.configure(out_.counters.lifecycle_events_overflow); !s) return s;
  configured_ = true;
  return Status::ok();
}

Status SvOnboard::transition(lifecycle::Transition t, double t_s) {
  if (t == lifecycle::Transition::kConfigure) return configure(params_);
  const lifecycle::State from = lifecycle_.state();
  if (Status s = lifecycle_.apply(t, t_s, out_.counters.lifecycle_events_overflow); !s) return s;
  // Stopped or cleaned up: not configured any more (configure() again brings it back).
  if (lifecycle_.state() == lifecycle::State::kStopped || lifecycle_.state() == lifecycle::State::kInitialized)
    configured_ = false;
  if (from == lifecycle::State::kRunning && lifecycle_.state() != lifecycle::State::kRunning && ready() &&
      !protocol::isResting(machine_.state()))
    (void)machine_.command(protocol::LocalCommand::kCancel, t_s, Reason::kFault);
  return Status::ok();
}

planning::TetherLimit SvOnboard::tether() const {
  planning::TetherLimit t;
  t.sv_position_in_local = planning::Vec2(nav_.x_m, nav_.y_m);
  t.length_m = params_.tether_length_m;
  return t;
}

planning::MissionSite SvOnboard::site() const {
  planning::MissionSite s;
  s.centre_in_local = planning::Vec2(params_.site_x_m, params_.site_y_m);
  s.max_distance_m = params_.site_radius_m;
  return s;
}

bool SvOnboard::pointFails(double x, double y, double margin_m, const Centres& tether, SvCheck& c,
                           std::uint64_t& units) const noexcept {
  // A sample stands for every point within margin_m of it (half the spacing along the path):
  // the tether and the site shrink by the margin, and a no-go polygon must be farther than it.
  Reason why = Reason::kNone;
  ++units;
  // Every test is written so that a NaN (a non-finite point, centre or margin) fails it: a
  // comparison with NaN is false, so each asks "is it certainly inside?", never "is it outside?".
  for (std::size_t k = 0; k < tether.count && k < tether.xy.size(); ++k)
    if (!(std::hypot(x - tether.xy[k][0], y - tether.xy[k][1]) <= params_.tether_length_m - margin_m))
      why = Reason::kTether;
  if (why == Reason::kNone &&
      !(std::hypot(x - params_.site_x_m, y - params_.site_y_m) <= params_.site_radius_m - margin_m)) {
    why = Reason::kMissionSite;
  } else if (why == Reason::kNone && geometry_) {
    const BPoint p(x, y);
    // A point farther than the margin from a polygon's bounding box is farther than it from
    // the polygon inside, so only a point near the box is tested exactly. The slack (far
    // above the rounding of the box distance, far below any margin that matters) leaves
    // every case rounding could decide to the exact test, so the verdict is the exact one.
    constexpr double kSlack_m = 1e-6;
    const double reach = margin_m + kSlack_m;
    for (const Geometry::Area& area : geometry_->no_go) {
      const Geometry::Box& b = area.box;
      ++units;
      const double dx = std::max(std::max(b.min_x - x, x - b.max_x), 0.0);
      const double dy = std::max(std::max(b.min_y - y, y - b.max_y), 0.0);
      if (dx > reach || dy > reach || dx * dx + dy * dy > reach * reach) continue;  // NaN: not skipped
      units += b.vertices;
      const BPolygon& poly = area.polygon;
      if (bg::covered_by(p, poly) || (!(margin_m <= 0.0) && !(bg::distance(p, poly) > margin_m))) {
        why = Reason::kBorder;
        break;
      }
    }
  }
  if (why == Reason::kNone) return false;
  c.passed = false;
  c.reason = why;
  c.worst_x_m = x;
  c.worst_y_m = y;
  return true;
}

SvCheck SvOnboard::checkRequest(const protocol::DockingRequest& r) const noexcept {
  SvCheck c;
  c.done = true;
  c.passed = true;
  c.subject = MsgType::kDockingRequest;
  if (!finite(r.tauv.x_m) || !finite(r.tauv.y_m)) {
    c.passed = false;
    c.reason = Reason::kFault;
    return c;
  }
  std::uint64_t units = 0;
  (void)pointFails(r.tauv.x_m, r.tauv.y_m, 0.0, Centres{}, c, units);
  return c;
}

SvCheck SvOnboard::checkTrajectory(const protocol::Trajectory& t, double sv_x_m, double sv_y_m) const noexcept {
  Centres tether;
  tether.xy[0] = {sv_x_m, sv_y_m};
  tether.count = 1;
  SvCheckJob job;
  beginCheck(t, tether, job);
  (void)advanceCheck(job, std::numeric_limits<std::uint64_t>::max());
  return job.result;
}

void SvOnboard::beginCheck(const protocol::Trajectory& t, const Centres& tether, SvCheckJob& job) const noexcept {
  job.path = planning::Path();
  job.tether = tether;
  job.segment = 0;
  job.sample = 0;
  job.calls = 0;
  job.units = 0;
  job.finished = false;
  SvCheck& c = job.result;
  c = SvCheck();
  c.done = true;
  c.passed = true;
  c.subject = MsgType::kTrajectory;
  // Machine::trajectoryFeasible with limits nothing real exceeds: 1..16 segments, finite,
  // lengths > 0, line radius 0, arc radius non-zero, a known kind. After it the conversion
  // cannot take its error path (which allocates).
  protocol::TauvRestrictions any;
  any.turn_radius_min_m = 0.0;
  any.depth_min_m = 0.0;
  any.depth_max_m = 1e300;
  if (!protocol::Machine::trajectoryFeasible(t, any) ||
      !planning::fromTrajectoryMessage(t, job.path, 1e300, 1e300).isOk()) {
    c.passed = false;
    c.reason = Reason::kTrajectoryInfeasible;
    job.finished = true;
  }
}

bool SvOnboard::advanceCheck(SvCheckJob& job, std::uint64_t budget) const noexcept {
  if (job.finished) return true;
  ++job.calls;
  SvCheck& c = job.result;
  std::uint64_t spent = 0;
  // Samples h = L / n apart along each segment (n = ceil(L / check_step_m), at most
  // kMaxSamplesPerSegment): every point of a line or an arc lies within h / 2 of a sample
  // (the straight distance is at most the arc length between them), so a sample that keeps
  // h / 2 inside the tether and the site and h / 2 away from every no-go polygon clears the
  // whole stretch it stands for. A segment longer than kMaxSamplesPerSegment steps would be
  // sampled more coarsely than configured: that is not approved automatically (a human is
  // asked). The loop ends: each pass moves one sample on, and there are at most
  // kMaxPathSegments * (kMaxSamplesPerSegment + 1).
  const int count = std::min(job.path.count, static_cast<int>(job.path.segments.size()));
  while (job.segment < count) {
    const planning::PathSegment& s = job.path.segments[static_cast<std::size_t>(job.segment)];
    // beginCheck() leaves only lengths that are finite and > 0, but the job is public: a path
    // put into it by hand is refused here, before a NaN count could reach the cast below.
    if (!finite(s.length_m) || !(s.length_m > 0.0)) {
      c.passed = false;
      c.reason = Reason::kTrajectoryInfeasible;
      break;
    }
    const double want = std::ceil(s.length_m / params_.check_step_m);
    const int n = !(want <= kMaxSamplesPerSegment) ? kMaxSamplesPerSegment : (want < 1.0 ? 1 : static_cast<int>(want));
    const double h = s.length_m / n;
    c.spacing_m = std::max(c.spacing_m, h);
    const planning::Vec2 p = s.pointAt(s.length_m * job.sample / n);
    // A sample that is not a point (an arc so tight that s / r overflows, e.g. r = 1e-310 m)
    // says nothing about where the path goes: refused, never approved.
    if (!finite(p.x()) || !finite(p.y())) {
      c.passed = false;
      c.reason = Reason::kTrajectoryInfeasible;
      c.worst_x_m = s.start_in_local.x();
      c.worst_y_m = s.start_in_local.y();
      break;
    }
    if (pointFails(p.x(), p.y(), 0.5 * h, job.tether, c, spent)) break;
    if (++job.sample > n) {
      ++job.segment;
      job.sample = 0;
    }
    if (spent >= budget && job.segment < count) {  // the verdict waits for the next call
      job.units += spent;
      return false;
    }
  }
  job.units += spent;
  if (c.passed && c.spacing_m > params_.check_step_m) {
    c.passed = false;
    c.needs_human = true;
    c.reason = Reason::kTrajectoryInfeasible;
  }
  c.steps = job.calls;
  job.finished = true;
  return true;
}

void SvOnboard::receive(const protocol::Message& m, double t_s) noexcept {
  if (!ready()) return;
  machine_.receive(m, t_s);  // the check reads the message the machine holds (Machine::heldMessage)
}

void SvOnboard::receive(const SvNavigation& nav, double t_s) noexcept {
  if (!ready()) return;
  if (!finite(t_s) || !finite(nav.x_m) || !finite(nav.y_m) || std::fabs(nav.x_m) > 1e7 || std::fabs(nav.y_m) > 1e7) {
    ++out_.counters.bad_navigation;
    return;
  }
  nav_ = nav;
  has_nav_ = true;
  nav_t_s_ = t_s;
}

void SvOnboard::reply(ExecCommandKind k, ExecReply r) noexcept {
  out_.exec.last_command = k;
  out_.exec.last_reply = r;
  if (r == ExecReply::kBadCommand) ++out_.counters.bad_commands;
}

void SvOnboard::receive(const ExecCommand& c, double t_s) noexcept {
  if (!ready()) return reply(c.kind, ExecReply::kNotRunning);
  if (!finite(t_s)) return reply(c.kind, ExecReply::kBadCommand);
  ++out_.counters.operator_commands;
  const bool running = lifecycle_.isRunning();
  const Reason why = c.reason == Reason::kNone ? Reason::kOperator : c.reason;
  const auto result = [](bool fired) { return fired ? ExecReply::kAccepted : ExecReply::kNotInThisState; };
  switch (c.kind) {
    case ExecCommandKind::kApprove:
      if (!running) return reply(c.kind, ExecReply::kNotRunning);
      if (!question_) return reply(c.kind, ExecReply::kNotInThisState);
      // The question on the screen is the message held now (not one that replaced it).
      if (machine_.heldMessage() == nullptr || machine_.heldMessage()->header.seq != question_seq_ ||
          machine_.heldMessage()->header.version != protocol::kProtocolVersion)
        return reply(c.kind, ExecReply::kNotInThisState);
      // A request's approval carries the SV's position (the tether's centre), and a question
      // asked for want of navigation is not answered blind: not without a fresh position.
      if ((question_subject_ == MsgType::kDockingRequest || question_for_nav_) && !navFresh(t_s))
        return reply(c.kind, ExecReply::kNotInThisState);
      return reply(c.kind, result(machine_.operatorCommand(protocol::OperatorAction::kApprove, t_s)));
    case ExecCommandKind::kDeny:
      if (!question_) return reply(c.kind, ExecReply::kNotInThisState);
      return reply(c.kind, result(machine_.operatorCommand(protocol::OperatorAction::kDeny, t_s,
                                                           c.reason == Reason::kNone ? Reason::kOperator : c.reason)));
    case ExecCommandKind::kRelease:
      if (!running) return reply(c.kind, ExecReply::kNotRunning);
      return reply(c.kind, result(machine_.operatorCommand(protocol::OperatorAction::kRelease, t_s)));
    case ExecCommandKind::kRestart:
      if (!running) return reply(c.kind, ExecReply::kNotRunning);
      return reply(c.kind, result(machine_.operatorCommand(protocol::OperatorAction::kRetry, t_s)));
    case ExecCommandKind::kGoToLoiter:
      return reply(c.kind, result(machine_.operatorCommand(protocol::OperatorAction::kLoiter, t_s)));
    case ExecCommandKind::kCancel:
      return reply(c.kind, result(machine_.command(protocol::LocalCommand::kCancel, t_s, why)));
    case ExecCommandKind::kStartDocking:
    case ExecCommandKind::kSetMission:
    case ExecCommandKind::kResumeMission:
      return reply(c.kind, ExecReply::kNotForThisVessel);
    default:
      return reply(c.kind, ExecReply::kBadCommand);
  }
}

void SvOnboard::collect(const protocol::Outputs& mo) noexcept {
  for (std::size_t i = 0; i < mo.message_count; ++i) {
    if (out_.message_count == out_.messages.size()) {
      ++out_.counters.outbox_overflow;
      break;
    }
    protocol::Outgoing o = mo.messages[i];
    protocol::Message& m = o.message;
    if (m.type() == MsgType::kSvApproval &&
        std::get<protocol::SvApproval>(m.body).subject == MsgType::kDockingRequest) {
      // The tether is about the SV's position when it first approved this attempt's request.
      if (m.header.attempt != approval_attempt_) {
        approval_attempt_ = m.header.attempt;
        approval_sv_ = params_.protocol.sv;
        approval_sv_.x_m = nav_.x_m;
        approval_sv_.y_m = nav_.y_m;
      }
      std::get<protocol::SvApproval>(m.body).sv = approval_sv_;
    }
    out_.messages[out_.message_count++] = o;
  }
  for (std::size_t i = 0; i < mo.event_count && out_.protocol_event_count < out_.protocol_events.size(); ++i)
    out_.protocol_events[out_.protocol_event_count++] = mo.events[i];
}

void SvOnboard::decide(const protocol::Outputs& mo, double t_s) noexcept {
  // Read before any command: a command clears the machine's Outputs that `mo` refers to.
  const bool needed = mo.operator_decision_needed;
  const MsgType subject = mo.held_subject;
  const std::uint16_t attempt = mo.attempt;
  const protocol::Message* held = machine_.heldMessage();
  // A trajectory check under way continues only while this same message is held, checked
  // and the module runs (otherwise it starts afresh).
  const bool had_job = job_active_;
  job_active_ = false;
  if (!needed || held == nullptr) {
    question_ = false;
    return;
  }
  const std::uint32_t seq = held->header.seq;
  const bool running = lifecycle_.isRunning();
  const bool nav_fresh = navFresh(t_s);
  const bool same_question =
      question_ && question_subject_ == subject && question_attempt_ == attempt && question_seq_ == seq;
  // A human has it, unless it was asked only for want of navigation and that is back: then
  // the check runs now.
  if (same_question && !(question_for_nav_ && nav_fresh && running)) return;
  const SvPolicyRule& r = rule(subject);
  Reason ask_why = Reason::kNone;
  bool for_nav = false;
  // The approval of a request carries the tether about the SV's position, and a trajectory is
  // checked against it: without a fresh one nothing is approved automatically (a human may,
  // once navigation is back).
  const bool needs_position = subject == MsgType::kDockingRequest || subject == MsgType::kTrajectory;
  const bool wrong_version = held->header.version != protocol::kProtocolVersion;
  if (wrong_version) {
    ask_why = Reason::kFault;  // the machine drops other versions; never approve one by policy
  } else if (subject == MsgType::kDockingRequest && !nav_fresh) {
    ask_why = Reason::kFault;
    for_nav = true;
  } else if (running && r.policy == SvPolicy::kApprove) {
    if (machine_.operatorCommand(protocol::OperatorAction::kApprove, t_s)) ++out_.counters.approved_auto;
    return;
  } else if (running && r.policy == SvPolicy::kCheck) {
    SvCheck c;
    if (subject == MsgType::kDockingRequest && held->type() == MsgType::kDockingRequest) {
      c = checkRequest(std::get<protocol::DockingRequest>(held->body));
    } else if (subject == MsgType::kTrajectory && held->type() == MsgType::kTrajectory && nav_fresh) {
      // The tether about where the SV is now and where it was when it approved this
      // attempt's request (the DS planned around that one).
      // The check spends kCheckBudgetPerStep per step; its verdict waits (at most
      // kCheckMaxSteps steps), with the centres of the step it began in.
      if (!had_job || job_attempt_ != attempt || job_seq_ != seq) {
        Centres tether;
        tether.xy[0] = {nav_.x_m, nav_.y_m};
        tether.count = 1;
        if (approval_attempt_ == attempt) {
          tether.xy[1] = {approval_sv_.x_m, approval_sv_.y_m};
          tether.count = 2;
        }
        beginCheck(std::get<protocol::Trajectory>(held->body), tether, job_);
        job_attempt_ = attempt;
        job_seq_ = seq;
      }
      if (!advanceCheck(job_, kCheckBudgetPerStep)) {
        job_active_ = true;
        return;
      }
      c = job_.result;
    }
    if (c.done) {
      out_.last_check = c;
      if (c.passed) {
        if (machine_.operatorCommand(protocol::OperatorAction::kApprove, t_s)) ++out_.counters.approved_auto;
        return;
      }
      if (!params_.ask_when_check_fails && !c.needs_human) {
        if (machine_.operatorCommand(protocol::OperatorAction::kDeny, t_s, c.reason)) ++out_.counters.denied_auto;
        return;
      }
      ask_why = c.reason;
    } else {
      ask_why = Reason::kFault;  // nothing to check against (no fresh SV navigation): a human decides
      for_nav = needs_position && !nav_fresh;
    }
  }
  if (same_question) {  // navigation is back but the check still asks: the human keeps it, with the new reason
    question_for_nav_ = for_nav;
    out_.exec.question_reason = ask_why;
    return;
  }
  // A human decides: the policy says ask, a failed check asks, or the module is not running.
  question_ = true;
  question_subject_ = subject;
  question_attempt_ = attempt;
  question_seq_ = seq;
  question_for_nav_ = for_nav;
  out_.exec.question_reason = ask_why;
  out_.exec.question_since_s = t_s;
  ++out_.counters.asked;
}

const SvOutputs& SvOnboard::step(double t_s, double dt_s) noexcept {
  out_.message_count = 0;
  out_.protocol_event_count = 0;
  out_.lifecycle_event_count = lifecycle_.take(out_.lifecycle_events);
  out_.exec.lifecycle = lifecycle_.state();
  if (!ready()) {
    out_.status = SvStatus::kNotConfigured;
    return out_;
  }
  if (!finite(t_s) || !finite(dt_s) || dt_s < 0.0) {
    out_.status = SvStatus::kBadTime;
    return out_;
  }
  // An automatic decision changes the machine; its messages come with a second step at the
  // same time (the machine's timers do not move). Both steps return the machine's one
  // Outputs, so it is collected before deciding.
  const protocol::Outputs& first = machine_.step(t_s);
  collect(first);
  decide(first, t_s);
  const protocol::Outputs& mo = machine_.step(t_s);
  collect(mo);
  if (!mo.operator_decision_needed) question_ = false;

  out_.status = navFresh(t_s) ? SvStatus::kOk : SvStatus::kNoNavigation;
  ExecStatus& e = out_.exec;
  e.protocol_state = mo.state;
  e.attempt = mo.attempt;
  e.outcome = mo.outcome;
  e.last_cause = mo.reason;
  e.ended_by = mo.ended_by;
  e.link_lost = mo.link_lost;
  e.operator_question_pending = question_;
  e.question_subject = question_ ? question_subject_ : MsgType::kNone;
  if (!question_) e.question_reason = Reason::kNone;
  return out_;
}

}  // namespace mobidock::onboard
