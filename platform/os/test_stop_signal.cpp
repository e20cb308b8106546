#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include "platform/os/StopSignal.hpp"

namespace slipnav {

TEST(StopSignal, SigtermSetsTheFlagInsteadOfKilling) {
  clear_stop_request();
  ASSERT_TRUE(install_stop_handlers());
  EXPECT_FALSE(stop_requested());
  ASSERT_EQ(raise(SIGTERM), 0);  // would kill the test without the handler
  EXPECT_TRUE(stop_requested());
  EXPECT_EQ(stop_signal(), SIGTERM);
  // The first signal is the one reported.
  ASSERT_EQ(raise(SIGINT), 0);
  EXPECT_EQ(stop_signal(), SIGTERM);
  clear_stop_request();
  restore_default_handlers();
}

TEST(StopSignal, SigintFromAnotherProcessPathIsSeen) {
  clear_stop_request();
  ASSERT_TRUE(install_stop_handlers());
  ASSERT_EQ(kill(getpid(), SIGINT), 0);
  EXPECT_EQ(stop_signal(), SIGINT);
  clear_stop_request();
  request_stop(SIGTERM);
  EXPECT_TRUE(stop_requested());
  clear_stop_request();
  EXPECT_FALSE(stop_requested());
  restore_default_handlers();
}

TEST(StopSignal, HandlerDoesNotRestartBlockingCalls) {
  clear_stop_request();
  ASSERT_TRUE(install_stop_handlers());
  struct sigaction current {};
  ASSERT_EQ(sigaction(SIGTERM, nullptr, &current), 0);
  EXPECT_EQ(current.sa_flags & SA_RESTART, 0);
  restore_default_handlers();
}

}  // namespace slipnav
