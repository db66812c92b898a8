// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The supply vessel's onboard docking software (Dahn et al., "Autonomous Docking
/// between a Mobile Subsea Docking Station and an AUV while in Motion", Sec. III, IV-A, IV-D):
/// its protocol machine (party SV), the approval policy for the messages the procedure
/// cannot continue without, the restrictions the SV contributes (its tether around its own
/// position, the mission site, no-go polygons), and the operator hook. docs/onboard.md,
/// "TAUV and SV onboard".
///
/// Approval policy, per message type: approve, deny with a stated reason, ask a human, or
/// check (the docking request's TAUV position against the mission site and the no-go
/// polygons; the trajectory, sampled h <= check_step_m apart, each sample clearing h / 2 about
/// it, so that every point between samples is covered: against the tether around the SV's
/// navigated position now and at its approval of the request, the mission site and the no-go
/// polygons; a segment that would need more than kMaxSamplesPerSegment samples is asked
/// about). The check reads the message the machine holds (Machine::heldMessage). A failed
/// check denies, or asks a human when ask_when_check_fails. The machine is configured to hold
/// every message whose policy is not a plain deny, and this component decides it in step():
/// so nothing is approved while the lifecycle is not running (the question then waits for a
/// human, or times out into a denial), while a configured deny always goes out at once.
///
/// Lifecycle: only running decides automatically, approves, releases or restarts; deny,
/// cancel and loiter (the safe commands) are taken in every configured state. Leaving running
/// during an attempt cancels it (reason kFault). The machine keeps answering the link in
/// every configured state.
///
/// Real time: receive() and step() are noexcept, allocate nothing (Boost.Geometry's
/// point-in-polygon test on polygons built at configure()), read no clock. A sample is tested
/// exactly against a no-go polygon only when it lies within its margin of the polygon's
/// bounding box (computed at configure()); the others cannot fail on it. step() spreads a
/// trajectory check over steps: it spends about kCheckBudgetPerStep work units per step (see
/// SvCheckJob) and the verdict waits until the check completes, at most kCheckMaxSteps steps.
/// configure() and transition() are set-up code.

#include "mobidock/lifecycle/lifecycle.hpp"
#include "mobidock/onboard/mission_executive.hpp"
#include "mobidock/planning/restrictions.hpp"
#include "mobidock/protocol/machine.hpp"
#include "mobidock/status.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace mobidock::onboard {

enum class SvPolicy : std::uint8_t { kApprove, kDeny, kAsk, kCheck, kCount };
inline constexpr const char* kSvPolicyNames[] = {"approve", "deny", "ask", "check"};
constexpr const char* toString(SvPolicy v) noexcept { return protocol::nameOf(v, kSvPolicyNames); }

struct SvPolicyRule {
  SvPolicy policy = SvPolicy::kApprove;
  protocol::Reason deny_reason = protocol::Reason::kOperator;  ///< with kDeny (sent on the wire)
};

inline constexpr int kMaxSamplesPerSegment = 64;
inline constexpr std::size_t kMaxNoGoPolygons = 16;
inline constexpr std::size_t kMaxNoGoVertices = 256;

/// Work a trajectory check may spend in one step() before its verdict waits for the next. A
/// unit is one sample's tether and site test, one polygon's bounding-box test, or one vertex
/// of a polygon the sample is tested against exactly. A step stops once it has spent the
/// budget, so it spends less than kCheckBudgetPerStep + kCheckMaxUnitsPerSample units.
inline constexpr std::uint32_t kCheckBudgetPerStep = 65536;
inline constexpr std::uint32_t kCheckMaxUnitsPerSample =
    static_cast<std::uint32_t>(1 + kMaxNoGoPolygons + kMaxNoGoPolygons * kMaxNoGoVertices);
inline constexpr std::uint32_t kCheckMaxUnits =
    static_cast<std::uint32_t>(protocol::kMaxPathSegments * (kMaxSamplesPerSegment + 1) * kCheckMaxUnitsPerSample);
/// The most steps a trajectory's verdict waits: each but the last spends at least the budget.
inline constexpr std::uint32_t kCheckMaxSteps = (kCheckMaxUnits + kCheckBudgetPerStep - 1) / kCheckBudgetPerStep;

struct SvOnboardParams {
  /// Timeouts, retries, failure policy, link-lost state. Its `sv` restrictions and `sv_rules`
  /// are replaced by the fields below.
  protocol::ProtocolParams protocol;
  double tether_length_m = 150.0;  ///< [m] usable horizontal reach of the DS's tether
  double site_x_m = 0.0;           ///< [m] mission site centre, local ENU
  double site_y_m = 0.0;           ///< [m]
  double site_radius_m = 1000.0;   ///< [m] docking stays within this of the site
  /// No-go areas (borders, shipping lanes), part of the mission configuration all parties
  /// share (not sent over the link); at most kMaxNoGoPolygons of at most kMaxNoGoVertices.
  std::vector<planning::NoGoPolygon> no_go;
  SvPolicyRule docking_request{SvPolicy::kCheck, protocol::Reason::kOperator};
  SvPolicyRule modalities{SvPolicy::kApprove, protocol::Reason::kOperator};
  SvPolicyRule accept{SvPolicy::kApprove, protocol::Reason::kOperator};
  SvPolicyRule trajectory{SvPolicy::kCheck, protocol::Reason::kOperator};
  SvPolicyRule trajectory_ack{SvPolicy::kApprove, protocol::Reason::kOperator};
  bool ask_when_check_fails = false;   ///< true: a failed check asks a human instead of denying
  double check_step_m = 5.0;           ///< [m] sampling step of the trajectory check, > 0
  double navigation_timeout_s = 30.0;  ///< [s] older SV navigation cannot be checked against: ask

  [[nodiscard]] Status validate() const;
};

/// The SV's own position, local ENU.
struct SvNavigation {
  double x_m = 0.0;  ///< [m]
  double y_m = 0.0;  ///< [m]
};

/// The result of the automatic check of one message.
struct SvCheck {
  bool done = false;  ///< a check ran
  bool passed = false;
  protocol::Reason reason = protocol::Reason::kNone;  ///< why it failed (kTether, kBorder, kMissionSite, ...)
  protocol::MsgType subject = protocol::MsgType::kNone;
  /// the check could not decide: a segment needed more than kMaxSamplesPerSegment samples,
  /// so the spacing exceeds check_step_m (a human is asked, reason trajectory_infeasible)
  bool needs_human = false;
  double spacing_m = 0.0;   ///< [m] the largest sample spacing h used (a sample clears h / 2 about it)
  std::uint32_t steps = 0;  ///< steps (SvOnboard::advanceCheck() calls) the verdict took
  double worst_x_m = 0.0;   ///< [m] the first point that failed
  double worst_y_m = 0.0;
};

/// Tether centres a trajectory is checked against (the SV now, and at its request approval).
struct SvTetherCentres {
  std::array<std::array<double, 2>, 2> xy{};
  std::size_t count = 0;
};

/// A trajectory check in progress, of fixed size: SvOnboard::beginCheck(), then
/// SvOnboard::advanceCheck() until it returns true. step() runs one for a held trajectory.
struct SvCheckJob {
  planning::Path path;      ///< the trajectory, converted once
  SvTetherCentres tether;   ///< fixed when the check began
  int segment = 0;          ///< the next sample: segment index
  int sample = 0;           ///< and sample index within it
  bool finished = true;     ///< result holds the verdict
  std::uint32_t calls = 0;  ///< advanceCheck() calls so far
  std::uint64_t units = 0;  ///< work units spent so far
  SvCheck result;
};

enum class SvStatus : std::uint8_t { kOk, kNotConfigured, kNoNavigation, kBadTime, kCount };
inline constexpr const char* kSvStatusNames[] = {"ok", "not_configured", "no_navigation", "bad_time"};
constexpr const char* toString(SvStatus v) noexcept { return protocol::nameOf(v, kSvStatusNames); }

struct SvCounters {
  std::uint32_t approved_auto = 0;  ///< approved by the policy (approve or a passed check)
  std::uint32_t denied_auto = 0;    ///< denied by a failed check
  std::uint32_t asked = 0;          ///< questions shown to a human
  std::uint32_t operator_commands = 0;
  std::uint32_t bad_navigation = 0;
  std::uint32_t bad_commands = 0;
  std::uint32_t outbox_overflow = 0;
  std::uint32_t lifecycle_events_overflow = 0;  ///< more than kMaxLifecycleEvents transitions between steps
};

struct SvOutputs {
  std::array<protocol::Outgoing, protocol::kMaxOutgoing> messages{};
  std::size_t message_count = 0;
  std::array<protocol::TransitionEvent, protocol::kMaxEvents> protocol_events{};
  std::size_t protocol_event_count = 0;
  std::array<LifecycleEvent, kMaxLifecycleEvents> lifecycle_events{};
  std::size_t lifecycle_event_count = 0;
  ExecStatus exec;     ///< includes the pending operator question
  SvCheck last_check;  ///< the latest automatic check
  SvStatus status = SvStatus::kNotConfigured;
  SvCounters counters;
};

class SvOnboard {
 public:
  SvOnboard();
  ~SvOnboard();
  SvOnboard(const SvOnboard&) = delete;
  SvOnboard& operator=(const SvOnboard&) = delete;
  /// Movable (a campaign runner holds them in a std::vector). A moved-from instance is not
  /// configured (its geometry went with the move) until configure() again.
  SvOnboard(SvOnboard&&) noexcept;
  SvOnboard& operator=(SvOnboard&&) noexcept;

  /// Validates `p`, builds the no-go polygons, configures the machine and brings the
  /// lifecycle to configured. Refused while connected, paused or running. Not real-time safe.
  [[nodiscard]] Status configure(const SvOnboardParams& p);
  /// A lifecycle transition at `t_s`; leaving running during an attempt cancels it. Not
  /// real-time safe.
  [[nodiscard]] Status transition(lifecycle::Transition t, double t_s);

  /// A protocol message from the link. Real-time safe.
  void receive(const protocol::Message& m, double t_s) noexcept;
  /// The SV's navigation solution. Real-time safe.
  void receive(const SvNavigation& nav, double t_s) noexcept;
  /// The operator's (or the mission executive's) command: approve, deny, cancel, release,
  /// restart, go to loiter. Real-time safe; the reply is in outputs().exec.
  void receive(const ExecCommand& c, double t_s) noexcept;

  /// Timers, automatic decisions and the outgoing messages at `t_s`. Real-time safe.
  const SvOutputs& step(double t_s, double dt_s) noexcept;

  const SvOutputs& outputs() const noexcept { return out_; }
  const protocol::Machine& machine() const noexcept { return machine_; }
  lifecycle::State lifecycleState() const noexcept { return lifecycle_.state(); }

  /// What the SV contributes to the negotiation (Sec. IV-D), for the shared mission
  /// configuration: the tether about its latest position, the site and the no-go polygons.
  planning::TetherLimit tether() const;
  planning::MissionSite site() const;
  const std::vector<planning::NoGoPolygon>& noGo() const { return params_.no_go; }

  /// The automatic check of a trajectory against the tether about (sv_x_m, sv_y_m), the site
  /// and the no-go polygons. Real-time safe.
  SvCheck checkTrajectory(const protocol::Trajectory& t, double sv_x_m, double sv_y_m) const noexcept;
  /// The same check, to be spread over calls: beginCheck() converts the trajectory (a path
  /// that cannot be converted finishes at once), advanceCheck() spends at least `budget`
  /// units (or finishes) and returns true when job.result holds the verdict. Real-time safe.
  void beginCheck(const protocol::Trajectory& t, const SvTetherCentres& tether, SvCheckJob& job) const noexcept;
  bool advanceCheck(SvCheckJob& job, std::uint64_t budget) const noexcept;
  /// The automatic check of a docking request (the TAUV's position: site, no-go). Real-time safe.
  SvCheck checkRequest(const protocol::DockingRequest& r) const noexcept;

 private:
  struct Geometry;
  bool ready() const noexcept { return configured_ && geometry_ != nullptr; }
  const SvPolicyRule& rule(protocol::MsgType t) const noexcept;
  void reply(ExecCommandKind k, ExecReply r) noexcept;
  void collect(const protocol::Outputs& mo) noexcept;
  void decide(const protocol::Outputs& mo, double t_s) noexcept;
  using Centres = SvTetherCentres;
  /// Tests one point; `units` grows by the work spent (see kCheckBudgetPerStep).
  bool pointFails(double x, double y, double margin_m, const Centres& tether, SvCheck& c,
                  std::uint64_t& units) const noexcept;
  bool navFresh(double t_s) const noexcept;

  SvOnboardParams params_;
  std::unique_ptr<Geometry> geometry_;
  LifecycleLog lifecycle_;  // the lifecycle and its transitions not yet reported
  protocol::Machine machine_;
  bool configured_ = false;
  SvNavigation nav_;
  bool has_nav_ = false;
  double nav_t_s_ = 0.0;
  // The approval of each attempt's request carries the SV's position at its first sending.
  std::uint16_t approval_attempt_ = 0;
  protocol::SvRestrictions approval_sv_{};
  // The question shown to a human (held subject and attempt), and since when.
  bool question_ = false;
  protocol::MsgType question_subject_ = protocol::MsgType::kNone;
  std::uint16_t question_attempt_ = 0;
  std::uint32_t question_seq_ = 0;  // the held message's sequence number
  // The trajectory check step() runs, for the held message (attempt, seq).
  SvCheckJob job_;
  bool job_active_ = false;
  std::uint16_t job_attempt_ = 0;
  std::uint32_t job_seq_ = 0;
  bool question_for_nav_ = false;  // asked only because the SV's navigation was missing
  SvOutputs out_;
};

}  // namespace mobidock::onboard
