// The overrun rule both loop clocks share (daemon/rt/period_lateness.hpp): work within the
// period is on time, work past the next deadline is late by the excess, and every whole period
// it ran through beyond that deadline is skipped.
#include <gtest/gtest.h>

#include "daemon/rt/period_lateness.hpp"

namespace ambd::daemon {
namespace {

constexpr double kPeriod_s = 1e-4;

TEST(PeriodLateness, WorkWithinThePeriodIsOnTimeAndSkipsNothing) {
  const PeriodLateness idle = lateness_of(0.0, kPeriod_s);
  EXPECT_DOUBLE_EQ(idle.late_s, -kPeriod_s);
  EXPECT_EQ(idle.skipped, 0);
  const PeriodLateness busy = lateness_of(0.9 * kPeriod_s, kPeriod_s);
  EXPECT_LT(busy.late_s, 0.0);
  EXPECT_EQ(busy.skipped, 0);
  // Ending exactly at the next deadline is not an overrun.
  EXPECT_EQ(lateness_of(kPeriod_s, kPeriod_s).late_s, 0.0);
  EXPECT_EQ(lateness_of(kPeriod_s, kPeriod_s).skipped, 0);
}

TEST(PeriodLateness, LateWorkWithinOneMorePeriodMissesOnlyTheNextDeadline) {
  const PeriodLateness l = lateness_of(1.5 * kPeriod_s, kPeriod_s);
  EXPECT_NEAR(l.late_s, 0.5 * kPeriod_s, 1e-18);
  EXPECT_EQ(l.skipped, 0);  // the next period starts at once, late: nothing skipped
}

TEST(PeriodLateness, EveryWholePeriodRunThroughIsSkipped) {
  // 2 ms of work at 10 kHz (an overrun fault's extra_s): 1.9 ms past the next deadline, so
  // that one and the 18 after it are skipped and the next period runs on the 20th, on time.
  const PeriodLateness l = lateness_of(2e-3, kPeriod_s);
  EXPECT_NEAR(l.late_s, 1.9e-3, 1e-15);
  EXPECT_EQ(l.skipped, 19);
  EXPECT_EQ(lateness_of(2.0 * kPeriod_s, kPeriod_s).skipped, 1);
  EXPECT_EQ(lateness_of(3.25 * kPeriod_s, kPeriod_s).skipped, 2);
  EXPECT_EQ(lateness_of(4.75 * kPeriod_s, kPeriod_s).skipped, 3);
}

}  // namespace
}  // namespace ambd::daemon
