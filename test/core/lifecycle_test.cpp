// SPDX-License-Identifier: Apache-2.0
#include "mobidock/lifecycle/lifecycle.hpp"

#include <gtest/gtest.h>

#include <map>
#include <utility>
#include <vector>

namespace mobidock::lifecycle {
namespace {

constexpr State kAllStates[] = {State::kStopped, State::kInitialized, State::kConfigured,
                                State::kConnected, State::kPaused, State::kRunning};
constexpr Transition kAllTransitions[] = {Transition::kInitialize, Transition::kConfigure, Transition::kConnect,
                                          Transition::kStart, Transition::kPause, Transition::kResume,
                                          Transition::kDisconnect, Transition::kCleanup, Transition::kStop};

// The legal table written out by hand, independently of target().
const std::map<std::pair<State, Transition>, State>& legal() {
  static const std::map<std::pair<State, Transition>, State> table = {
      {{State::kStopped, Transition::kInitialize}, State::kInitialized},
      {{State::kInitialized, Transition::kConfigure}, State::kConfigured},
      {{State::kConfigured, Transition::kConfigure}, State::kConfigured},
      {{State::kConfigured, Transition::kConnect}, State::kConnected},
      {{State::kConfigured, Transition::kCleanup}, State::kInitialized},
      {{State::kConnected, Transition::kStart}, State::kRunning},
      {{State::kConnected, Transition::kDisconnect}, State::kConfigured},
      {{State::kRunning, Transition::kPause}, State::kPaused},
      {{State::kPaused, Transition::kResume}, State::kRunning},
      {{State::kPaused, Transition::kDisconnect}, State::kConfigured},
  };
  return table;
}

// Drives a fresh lifecycle into `s` through legal transitions.
Lifecycle reach(State s) {
  Lifecycle lc;
  const std::map<State, std::vector<Transition>> path = {
      {State::kStopped, {}},
      {State::kInitialized, {Transition::kInitialize}},
      {State::kConfigured, {Transition::kInitialize, Transition::kConfigure}},
      {State::kConnected, {Transition::kInitialize, Transition::kConfigure, Transition::kConnect}},
      {State::kRunning, {Transition::kInitialize, Transition::kConfigure, Transition::kConnect, Transition::kStart}},
      {State::kPaused,
       {Transition::kInitialize, Transition::kConfigure, Transition::kConnect, Transition::kStart, Transition::kPause}},
  };
  for (Transition t : path.at(s)) EXPECT_TRUE(lc.apply(t).isOk());
  EXPECT_EQ(lc.state(), s);
  return lc;
}

TEST(Lifecycle, StartsStopped) { EXPECT_EQ(Lifecycle().state(), State::kStopped); }

TEST(Lifecycle, EveryStateAndTransitionPairBehavesAsTheTable) {
  for (State s : kAllStates) {
    for (Transition t : kAllTransitions) {
      Lifecycle lc = reach(s);
      const Status st = lc.apply(t);
      auto it = legal().find({s, t});
      if (t == Transition::kStop) {
        EXPECT_TRUE(st.isOk()) << toString(s);
        EXPECT_EQ(lc.state(), State::kStopped);
      } else if (it != legal().end()) {
        EXPECT_TRUE(st.isOk()) << toString(s) << " --" << toString(t);
        EXPECT_EQ(lc.state(), it->second) << toString(s) << " --" << toString(t);
      } else {
        EXPECT_EQ(st.code(), StatusCode::kIllegalTransition) << toString(s) << " --" << toString(t);
        EXPECT_EQ(lc.state(), s) << "refused transition changed the state";
        EXPECT_NE(st.message().find(toString(t)), std::string::npos) << st.message();
        EXPECT_NE(st.message().find(toString(s)), std::string::npos) << st.message();
      }
    }
  }
}

TEST(Lifecycle, PauseResumeCycleKeepsRunning) {
  Lifecycle lc = reach(State::kRunning);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(lc.apply(Transition::kPause));
    ASSERT_TRUE(lc.apply(Transition::kResume));
  }
  EXPECT_TRUE(lc.isRunning());
}

TEST(Lifecycle, CannotStartWithoutConnecting) {
  Lifecycle lc = reach(State::kConfigured);
  EXPECT_FALSE(lc.apply(Transition::kStart));
  EXPECT_EQ(lc.state(), State::kConfigured);
}

}  // namespace
}  // namespace mobidock::lifecycle
