// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The module state machine of the docking paper (Sec. III, after Kampmann et al. 2022):
/// every component is stopped, initialized, configured, connected, paused or running.
///
///   stopped --initialize--> initialized --configure--> configured --connect--> connected
///   connected --start--> running --pause--> paused --resume--> running
///   configured --configure--> configured            (reconfigure while idle)
///   connected | paused --disconnect--> configured
///   configured --cleanup--> initialized
///   any --stop--> stopped                           (always legal: the safe way out)
///
/// Every other (state, transition) pair is refused with kIllegalTransition and the state
/// is left unchanged. `apply` is real-time safe only in its success path; a refusal builds a
/// message (allocates), which is acceptable because refusals are set-up errors.

#include "mobidock/status.hpp"

#include <array>
#include <optional>
#include <string>

namespace mobidock::lifecycle {

enum class State { kStopped, kInitialized, kConfigured, kConnected, kPaused, kRunning };
enum class Transition { kInitialize, kConfigure, kConnect, kStart, kPause, kResume, kDisconnect, kCleanup, kStop };

inline const char* toString(State s) {
  switch (s) {
    case State::kStopped: return "stopped";
    case State::kInitialized: return "initialized";
    case State::kConfigured: return "configured";
    case State::kConnected: return "connected";
    case State::kPaused: return "paused";
    case State::kRunning: return "running";
  }
  return "unknown";
}

inline const char* toString(Transition t) {
  switch (t) {
    case Transition::kInitialize: return "initialize";
    case Transition::kConfigure: return "configure";
    case Transition::kConnect: return "connect";
    case Transition::kStart: return "start";
    case Transition::kPause: return "pause";
    case Transition::kResume: return "resume";
    case Transition::kDisconnect: return "disconnect";
    case Transition::kCleanup: return "cleanup";
    case Transition::kStop: return "stop";
  }
  return "unknown";
}

/// The target state of `t` from `from`, or nullopt if the transition is illegal there.
constexpr std::optional<State> target(State from, Transition t) {
  switch (t) {
    case Transition::kStop: return State::kStopped;
    case Transition::kInitialize:
      return from == State::kStopped ? std::optional<State>(State::kInitialized) : std::nullopt;
    case Transition::kConfigure:
      return (from == State::kInitialized || from == State::kConfigured)
                 ? std::optional<State>(State::kConfigured) : std::nullopt;
    case Transition::kConnect:
      return from == State::kConfigured ? std::optional<State>(State::kConnected) : std::nullopt;
    case Transition::kStart:
      return from == State::kConnected ? std::optional<State>(State::kRunning) : std::nullopt;
    case Transition::kPause:
      return from == State::kRunning ? std::optional<State>(State::kPaused) : std::nullopt;
    case Transition::kResume:
      return from == State::kPaused ? std::optional<State>(State::kRunning) : std::nullopt;
    case Transition::kDisconnect:
      return (from == State::kConnected || from == State::kPaused)
                 ? std::optional<State>(State::kConfigured) : std::nullopt;
    case Transition::kCleanup:
      return from == State::kConfigured ? std::optional<State>(State::kInitialized) : std::nullopt;
  }
  return std::nullopt;
}

/// Holds one module's lifecycle state and enforces the legal transitions.
class Lifecycle {
 public:
  State state() const { return state_; }

  /// Applies `t`; on refusal the state is unchanged and the status names both.
  Status apply(Transition t) {
    const std::optional<State> next = target(state_, t);
    if (!next) {
      return Status(StatusCode::kIllegalTransition, std::string("illegal transition '") + toString(t) +
                                                        "' from state '" + toString(state_) + "'");
    }
    state_ = *next;
    return Status::ok();
  }

  bool isRunning() const { return state_ == State::kRunning; }

 private:
  State state_ = State::kStopped;
};

}  // namespace mobidock::lifecycle
