// SPDX-License-Identifier: Apache-2.0
#include "mobidock/onboard/tauv_onboard.hpp"

#include "mobidock/config/range.hpp"
#include "mobidock/geo/frames.hpp"
#include "mobidock/planning/trajectory_message.hpp"

#include <cmath>

namespace mobidock::onboard {

namespace {

using protocol::State;

bool finite(double v) noexcept { return std::isfinite(v); }

// A state in which the TAUV flies the path once it has entered the approach of this attempt.
bool pathState(State s) noexcept {
  return s == State::kApproach || s == State::kDocked || s == State::kDisengaging || s == State::kReleasing;
}

}  // namespace

Status TauvOnboardParams::validate() const {
  using config::Range;
  if (Status s = config::requireRanges({
          {"speed_min_mps", speed_min_mps, Range::closed(0.0, 20.0, "m/s")},
          {"speed_max_mps", speed_max_mps, Range::aboveLow(0.0, 20.0, "m/s")},
          {"turn_radius_min_m", turn_radius_min_m, Range::closed(0.0, 10000.0, "m")},
          {"depth_min_m", depth_min_m, Range::closed(0.0, 11000.0, "m")},
          {"depth_max_m", depth_max_m, Range::closed(0.0, 11000.0, "m")},
          {"mission.yaw_rad", mission.yaw_rad, Range::closed(-100.0, 100.0, "rad")},
          {"mission.speed_mps", mission.speed_mps, Range::closed(0.0, 20.0, "m/s")},
          {"mission.depth_m", mission.depth_m, Range::closed(0.0, 11000.0, "m")},
          {"loiter_x_m", loiter_x_m, Range::closed(-1e7, 1e7, "m")},
          {"loiter_y_m", loiter_y_m, Range::closed(-1e7, 1e7, "m")},
          {"loiter_radius_m", loiter_radius_m, Range::aboveLow(0.0, 1e5, "m")},
          {"loiter_speed_mps", loiter_speed_mps, Range::aboveLow(0.0, 20.0, "m/s")},
          {"loiter_depth_m", loiter_depth_m, Range::closed(0.0, 11000.0, "m")},
          {"loiter_lookahead_m", loiter_lookahead_m, Range::aboveLow(0.0, 1e4, "m")},
          {"navigation_timeout_s", navigation_timeout_s, Range::aboveLow(0.0, 3600.0, "s")},
      });
      !s)
    return s;
  if (!(speed_max_mps >= speed_min_mps))
    return Status::invalid("speed_max_mps must be >= speed_min_mps (" + formatNumber(speed_min_mps) + " m/s), got " +
                           formatNumber(speed_max_mps));
  if (!(depth_max_m >= depth_min_m))
    return Status::invalid("depth_max_m must be >= depth_min_m (" + formatNumber(depth_min_m) + " m), got " +
                           formatNumber(depth_max_m));
  if (!(loiter_radius_m >= turn_radius_min_m))
    return Status::invalid("loiter_radius_m must be >= turn_radius_min_m (" + formatNumber(turn_radius_min_m) +
                           " m), got " + formatNumber(loiter_radius_m));
  if (!(loiter_speed_mps >= speed_min_mps && loiter_speed_mps <= speed_max_mps))
    return Status::invalid("loiter_speed_mps must be in [speed_min_mps, speed_max_mps], got " +
                           formatNumber(loiter_speed_mps));
  if (!(loiter_depth_m >= depth_min_m && loiter_depth_m <= depth_max_m))
    return Status::invalid("loiter_depth_m must be in [depth_min_m, depth_max_m], got " + formatNumber(loiter_depth_m));
  if (Status s = follower.validate(); !s) return Status::invalid("follower." + s.message());
  protocol::ProtocolParams pp = protocol;
  pp.tauv.speed_min_mps = speed_min_mps;
  pp.tauv.speed_max_mps = speed_max_mps;
  pp.tauv.turn_radius_min_m = turn_radius_min_m;
  pp.tauv.depth_min_m = depth_min_m;
  pp.tauv.depth_max_m = depth_max_m;
  if (Status s = pp.validate(); !s) return Status::invalid("protocol." + s.message());
  return Status::ok();
}

Status TauvOnboard::configure(const TauvOnboardParams& p) {
  const lifecycle::State ls = lifecycle_.state();
  if (ls == lifecycle::State::kConnected || ls == lifecycle::State::kPaused || ls == lifecycle::State::kRunning)
    return Status(StatusCode::kIllegalTransition, std::string("configure refused in lifecycle state '") +
                                                      lifecycle::toString(ls) + "': disconnect first");
  if (Status s = p.validate(); !s) return s;
  protocol::ProtocolParams pp = p.protocol;
  pp.tauv.speed_min_mps = p.speed_min_mps;
  pp.tauv.speed_max_mps = p.speed_max_mps;
  pp.tauv.turn_radius_min_m = p.turn_radius_min_m;
  pp.tauv.depth_min_m = p.depth_min_m;
  pp.tauv.depth_max_m = p.depth_max_m;
  if (Status s = machine_.configure(protocol::Party::kTauv, pp); !s) return s;
  if (Status s = follower_.configure(p.follower); !s) return s;
  params_ = p;
  params_.protocol = pp;
  mission_ = p.mission;
  has_nav_ = false;
  request_attempt_ = 0;
  path_loaded_ = false;
  path_rejected_ = false;
  path_attempt_ = 0;
  path_id_ = 0;
  approach_attempt_ = 0;
  mission_resumed_ = false;
  mission_resumed_attempt_ = 0;
  out_ = TauvOutputs();
  if (Status s = lifecycle_.configure(out_.counters.lifecycle_events_overflow); !s) return s;
  configured_ = true;
  return Status::ok();
}

Status TauvOnboard::transition(lifecycle::Transition t, double t_s) {
  if (t == lifecycle::Transition::kConfigure) return configure(params_);
  const lifecycle::State from = lifecycle_.state();
  if (Status s = lifecycle_.apply(t, t_s, out_.counters.lifecycle_events_overflow); !s) return s;
  // Stopped or cleaned up: not configured any more (configure() again brings it back).
  if (lifecycle_.state() == lifecycle::State::kStopped || lifecycle_.state() == lifecycle::State::kInitialized)
    configured_ = false;
  if (from == lifecycle::State::kRunning && lifecycle_.state() != lifecycle::State::kRunning && configured_ &&
      !protocol::isResting(machine_.state()))
    (void)machine_.command(protocol::LocalCommand::kCancel, t_s, protocol::Reason::kFault);
  return Status::ok();
}

void TauvOnboard::receive(const protocol::Message& m, double t_s) noexcept {
  if (!configured_) return;
  machine_.receive(m, t_s);
}

void TauvOnboard::receive(const TauvNavigation& nav, double t_s) noexcept {
  if (!configured_) return;
  if (!finite(t_s) || !finite(nav.x_m) || !finite(nav.y_m) || !finite(nav.depth_m) || !finite(nav.yaw_rad) ||
      !finite(nav.speed_mps) || std::fabs(nav.x_m) > planning::PathFollower::kMaxCoordinateM ||
      std::fabs(nav.y_m) > planning::PathFollower::kMaxCoordinateM) {
    ++out_.counters.bad_navigation;
    return;
  }
  nav_ = nav;
  has_nav_ = true;
  nav_t_s_ = t_s;
}

void TauvOnboard::reply(ExecCommandKind k, ExecReply r) noexcept {
  out_.exec.last_command = k;
  out_.exec.last_reply = r;
  if (r == ExecReply::kBadCommand) ++out_.counters.bad_commands;
}

void TauvOnboard::receive(const ExecCommand& c, double t_s) noexcept {
  if (!configured_) return reply(c.kind, ExecReply::kNotRunning);
  if (!finite(t_s)) return reply(c.kind, ExecReply::kBadCommand);
  const bool running = lifecycle_.isRunning();
  const protocol::Reason why = c.reason == protocol::Reason::kNone ? protocol::Reason::kOperator : c.reason;
  switch (c.kind) {
    case ExecCommandKind::kSetMission: {
      const MissionSetpoints& m = c.mission;
      // The vehicle's own ranges (the autopilot is not asked for what it cannot hold).
      if (!finite(m.yaw_rad) || !(m.speed_mps >= params_.speed_min_mps && m.speed_mps <= params_.speed_max_mps) ||
          !(m.depth_m >= params_.depth_min_m && m.depth_m <= params_.depth_max_m))
        return reply(c.kind, ExecReply::kBadCommand);
      mission_ = m;
      return reply(c.kind, ExecReply::kAccepted);
    }
    case ExecCommandKind::kStartDocking:
      // Only a running module starts an attempt, and only with a navigation solution for the
      // request's restrictions (the DS plans from them).
      if (!running) return reply(c.kind, ExecReply::kNotRunning);
      if (!navFresh(t_s)) return reply(c.kind, ExecReply::kNotInThisState);
      return reply(c.kind, machine_.command(protocol::LocalCommand::kStart, t_s) ? ExecReply::kAccepted
                                                                                 : ExecReply::kNotInThisState);
    case ExecCommandKind::kCancel:  // stopping is always allowed
      return reply(c.kind, machine_.command(protocol::LocalCommand::kCancel, t_s, why) ? ExecReply::kAccepted
                                                                                       : ExecReply::kNotInThisState);
    case ExecCommandKind::kRestart:
      if (!running) return reply(c.kind, ExecReply::kNotRunning);
      if (!navFresh(t_s)) return reply(c.kind, ExecReply::kNotInThisState);  // as kStartDocking
      return reply(c.kind, machine_.operatorCommand(protocol::OperatorAction::kRetry, t_s)
                               ? ExecReply::kAccepted
                               : ExecReply::kNotInThisState);
    case ExecCommandKind::kGoToLoiter:  // a safe end: allowed in any lifecycle state
      return reply(c.kind, machine_.operatorCommand(protocol::OperatorAction::kLoiter, t_s)
                               ? ExecReply::kAccepted
                               : ExecReply::kNotInThisState);
    case ExecCommandKind::kResumeMission: {
      // From a resting end without a new attempt (loiter, or the operator's wait, which times
      // out into loiter): the mission set-points again. The machine stays where it is, so the
      // others see nothing change, and a later start or restart begins a new attempt.
      const State s = machine_.state();
      if (s != State::kLoiter && s != State::kAwaitOperator) return reply(c.kind, ExecReply::kNotInThisState);
      mission_resumed_ = true;
      mission_resumed_attempt_ = machine_.attempt();
      return reply(c.kind, ExecReply::kAccepted);
    }
    case ExecCommandKind::kApprove:
    case ExecCommandKind::kDeny:
    case ExecCommandKind::kRelease:
      return reply(c.kind, ExecReply::kNotForThisVessel);
    default:
      return reply(c.kind, ExecReply::kBadCommand);
  }
}

void TauvOnboard::loadPathIfNew() noexcept {
  const State s = machine_.state();
  if (s != State::kTrajectoryAcked && s != State::kApproach && s != State::kDocked) return;
  const protocol::Trajectory& tr = machine_.trajectory();
  if ((path_loaded_ || path_rejected_) && path_attempt_ == machine_.attempt() && path_id_ == tr.id) return;
  path_attempt_ = machine_.attempt();
  path_id_ = tr.id;
  path_loaded_ = false;
  path_rejected_ = true;
  // The machine acknowledged it only if Machine::trajectoryFeasible held: 1..16 segments, all
  // finite, lengths > 0, lines of radius 0, arcs no tighter than the TAUV turns, depths in
  // range, and every join within the tolerance that covers the wire format's rounding of it
  // (wireJoinTolerance(tr, join): the trajectory crossed the link in fixed point, so its
  // segments no longer join exactly). So the conversion cannot fail on those (its error path,
  // which allocates, is not reached), and the follower is given the largest of the join
  // tolerances, which admits every join already checked.
  planning::Path path;
  if (!protocol::Machine::trajectoryFeasible(tr, params_.protocol.tauv)) return;
  if (!planning::fromTrajectoryMessage(tr, path, 1e300, 1e300).isOk()) return;
  const planning::JoinTolerance tol = planning::wireJoinTolerance(tr);
  const double v = machine_.modalities().speed_mps;
  if (!(v > 0.0 && v <= 20.0)) return;
  if (!follower_.setPath(path, v, tol.position_m, tol.yaw_rad).isOk()) return;
  path_loaded_ = true;
  path_rejected_ = false;
  ++out_.counters.paths_loaded;
}

bool TauvOnboard::navFresh(double t_s) const noexcept {
  return has_nav_ && t_s - nav_t_s_ <= params_.navigation_timeout_s;
}

TauvSetpoints TauvOnboard::missionSetpoints() const noexcept {
  TauvSetpoints sp;
  sp.yaw_rad = geo::wrapAngle(mission_.yaw_rad);
  sp.heading_rad = geo::headingFromEnuYaw(sp.yaw_rad);
  sp.speed_mps = mission_.speed_mps;
  sp.depth_m = mission_.depth_m;
  sp.source = SetpointSource::kMission;
  return sp;
}

TauvSetpoints TauvOnboard::loiterSetpoints() const noexcept {
  // Counter-clockwise circle of radius R about the loiter point, with the LOS law of the
  // path follower's arcs (path_follower.hpp): e = R - d, yaw_d = phi + pi/2 + atan((d - R) / Delta),
  // phi the bearing of the vehicle from the centre, d its distance. Far away this points at
  // the centre (yaw_d -> phi + pi), on the circle it is the tangent.
  TauvSetpoints sp;
  sp.speed_mps = params_.loiter_speed_mps;
  sp.depth_m = params_.loiter_depth_m;
  sp.source = SetpointSource::kLoiter;
  const double dx = nav_.x_m - params_.loiter_x_m;
  const double dy = nav_.y_m - params_.loiter_y_m;
  const double d = std::hypot(dx, dy);
  const double r = params_.loiter_radius_m;
  if (d < 1e-6) {
    sp.yaw_rad = geo::wrapAngle(nav_.yaw_rad);  // at the centre every bearing is as good: keep the course
  } else {
    sp.yaw_rad = geo::wrapAngle(std::atan2(dy, dx) + 0.5 * geo::kPi + std::atan((d - r) / params_.loiter_lookahead_m));
    if (std::fabs(d - r) <= params_.loiter_lookahead_m) sp.yaw_rate_feedforward_radps = sp.speed_mps / r;
  }
  sp.heading_rad = geo::headingFromEnuYaw(sp.yaw_rad);
  return sp;
}

void TauvOnboard::patchRequest(protocol::Message& m) noexcept {
  if (m.type() != protocol::MsgType::kDockingRequest) return;
  if (m.header.attempt != request_attempt_) {
    request_attempt_ = m.header.attempt;
    request_ = params_.protocol.tauv;
    request_.x_m = nav_.x_m;
    request_.y_m = nav_.y_m;
    request_.depth_m = nav_.depth_m;
    request_.heading_rad = nav_.yaw_rad;
    request_.speed_mps = nav_.speed_mps;
  }
  std::get<protocol::DockingRequest>(m.body).tauv = request_;
}

const TauvOutputs& TauvOnboard::step(double t_s, double dt_s) noexcept {
  out_.message_count = 0;
  out_.protocol_event_count = 0;
  out_.lifecycle_event_count = 0;
  out_.lifecycle_event_count = lifecycle_.take(out_.lifecycle_events);
  out_.exec.lifecycle = lifecycle_.state();
  if (!configured_) {
    out_.status = TauvStatus::kNotConfigured;
    out_.setpoints = TauvSetpoints();
    return out_;
  }
  if (!finite(t_s) || !finite(dt_s) || dt_s < 0.0) {
    out_.status = TauvStatus::kBadTime;
    return out_;
  }
  const bool running = lifecycle_.isRunning();
  const bool nav_fresh = navFresh(t_s);

  loadPathIfNew();
  const State s = machine_.state();
  // The approach needs the TAUV on the agreed path; a path it cannot form ends the attempt
  // rather than leave the DS homing on a guess.
  bool cancelled_for_nav = false;
  if (path_rejected_ && path_attempt_ == machine_.attempt() &&
      (s == State::kTrajectoryAcked || s == State::kApproach || s == State::kDocked)) {
    if (machine_.command(protocol::LocalCommand::kCancel, t_s, protocol::Reason::kTrajectoryInfeasible))
      ++out_.counters.paths_rejected;
  } else if ((!running || !nav_fresh) && !protocol::isResting(s) && s != State::kDisengaging) {
    // Every attempt needs a running module that knows where it is: the request carries its
    // navigation, the DS plans from it, and the approach follows the path with it. This holds
    // in every step, not only when the module leaves running, so the attempts the machine
    // begins on its own (an automatic restart after restart_delay_s, the SV's restart over the
    // link) while it is paused or blind are cancelled at once (a restart wait goes back to
    // idle). The disengage itself is the way out and runs to its end.
    cancelled_for_nav = machine_.command(protocol::LocalCommand::kCancel, t_s, protocol::Reason::kFault) && !nav_fresh;
  }

  const protocol::Outputs& mo = machine_.step(t_s);
  for (std::size_t i = 0; i < mo.message_count; ++i) {
    if (out_.message_count == out_.messages.size()) {
      ++out_.counters.outbox_overflow;
      break;
    }
    protocol::Outgoing o = mo.messages[i];
    patchRequest(o.message);
    out_.messages[out_.message_count++] = o;
  }
  for (std::size_t i = 0; i < mo.event_count && i < out_.protocol_events.size(); ++i)
    out_.protocol_events[i] = mo.events[i];
  out_.protocol_event_count =
      mo.event_count < out_.protocol_events.size() ? mo.event_count : out_.protocol_events.size();

  // Set-points for the state the machine is in now. The disengage keeps the path only after
  // an approach of this attempt began (a cancel before it leaves the TAUV on its mission).
  const State now = mo.state;
  for (std::size_t i = 0; i < out_.protocol_event_count; ++i)
    if (out_.protocol_events[i].to == State::kApproach) approach_attempt_ = mo.attempt;
  if (now == State::kApproach) approach_attempt_ = mo.attempt;
  if (mission_resumed_ &&
      (mission_resumed_attempt_ != mo.attempt || (now != State::kLoiter && now != State::kAwaitOperator)))
    mission_resumed_ = false;  // a new attempt, or the machine left the resting end
  const bool follow =
      running && path_loaded_ && path_attempt_ == mo.attempt && approach_attempt_ == mo.attempt && pathState(now);
  const bool loiter = running && now == State::kLoiter && !mission_resumed_;
  const SetpointSource previous = out_.setpoints.source;
  out_.status = TauvStatus::kOk;
  if (follow && nav_fresh) {
    planning::FollowerInput in;
    in.position_in_local = planning::Vec2(nav_.x_m, nav_.y_m);
    in.yaw_rad = nav_.yaw_rad;
    out_.follower = follower_.step(in);
    TauvSetpoints sp;
    sp.yaw_rad = out_.follower.yaw_setpoint_rad;
    sp.heading_rad = out_.follower.heading_setpoint_rad;
    sp.speed_mps = out_.follower.speed_setpoint_mps;
    sp.depth_m = out_.follower.depth_setpoint_m;
    sp.yaw_rate_feedforward_radps = out_.follower.yaw_rate_feedforward_radps;
    sp.source = SetpointSource::kPath;
    out_.setpoints = sp;
    if (out_.follower.status == planning::FollowerStatus::kOffPath) out_.status = TauvStatus::kOffPath;
  } else if (follow && previous == SetpointSource::kPath) {
    // Blind on the path (the attempt was just cancelled for it, or navigation went stale in
    // the disengage): hold the follower's last output. The DS is close and backs away from a
    // TAUV doing what was agreed; a jump to the mission heading would turn it into the DS.
    out_.setpoints.yaw_rate_feedforward_radps = 0.0;
  } else if (loiter && nav_fresh) {
    out_.setpoints = loiterSetpoints();
  } else if (loiter && previous == SetpointSource::kLoiter) {
    out_.setpoints.yaw_rate_feedforward_radps = 0.0;  // blind: hold the last loiter set-point
  } else if (loiter && has_nav_) {
    out_.setpoints = loiterSetpoints();  // entered loiter blind: steer once from the last fix, then hold
    out_.setpoints.yaw_rate_feedforward_radps = 0.0;
  } else {
    out_.setpoints = missionSetpoints();
  }
  if (!nav_fresh && (cancelled_for_nav || follow || loiter)) out_.status = TauvStatus::kNoNavigation;
  if (path_rejected_ && path_attempt_ == mo.attempt) out_.status = TauvStatus::kPathRejected;

  ExecStatus& e = out_.exec;
  e.protocol_state = mo.state;
  e.attempt = mo.attempt;
  e.outcome = mo.outcome;
  e.last_cause = mo.reason;
  e.ended_by = mo.ended_by;
  e.link_lost = mo.link_lost;
  e.operator_question_pending = false;  // questions are the SV's
  e.question_subject = protocol::MsgType::kNone;
  return out_;
}

}  // namespace mobidock::onboard
