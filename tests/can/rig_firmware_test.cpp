// The rig firmware's state machine on an injected clock (daemon/rigsim/rig_firmware.hpp):
// exact, so the dead-man's timing is checked here to the period, where a real-time run on a
// loaded machine could not.
#include "daemon/rigsim/rig_firmware.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ambd::rigsim {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kPeriod = 250'000;  // 4 kHz

// Commands every period from `from` for `duration`, ticking each period; the time reached.
std::int64_t command(RigFirmware& fw, std::int64_t from, std::int64_t duration, bool coils) {
  std::int64_t t = from;
  for (; t < from + duration; t += kPeriod) {
    fw.on_valid_command(t, coils);
    (void)fw.tick(t);
  }
  return t;
}

TEST(RigFirmware, InitThenReadyOnTheFirstCommandThenActiveOnCoilsEnable) {
  RigFirmware fw({});
  EXPECT_EQ(fw.state(), FirmwareState::kInit);
  (void)fw.tick(10 * kMs);  // no command yet: no dead-man either
  EXPECT_EQ(fw.state(), FirmwareState::kInit);
  fw.on_valid_command(11 * kMs, true);
  EXPECT_EQ(fw.state(), FirmwareState::kReady);  // the first command never energises
  EXPECT_FALSE(fw.coils_allowed());
  fw.on_valid_command(11 * kMs + kPeriod, true);
  EXPECT_EQ(fw.state(), FirmwareState::kActive);
  EXPECT_TRUE(fw.coils_allowed());
  fw.on_valid_command(11 * kMs + 2 * kPeriod, false);
  EXPECT_EQ(fw.state(), FirmwareState::kReady);
}

TEST(RigFirmware, DeadManGoesSafeWithinMPlusOnePeriod) {
  for (const std::int64_t m_ms : {1, 20, 250}) {
    RigFirmware fw({.dead_man_ns = m_ms * kMs});
    const std::int64_t end = command(fw, 0, 50 * kMs, true);
    ASSERT_EQ(fw.state(), FirmwareState::kActive);
    const std::int64_t last = end - kPeriod;
    std::int64_t safe_at = -1;
    for (std::int64_t t = end; t < end + 300 * kMs; t += kPeriod) {
      if (fw.tick(t)) {
        safe_at = t;
        break;
      }
      ASSERT_EQ(fw.state(), FirmwareState::kActive) << "t " << t;
    }
    ASSERT_GE(safe_at, 0) << "M " << m_ms << " ms: never went safe";
    EXPECT_GT(safe_at - last, m_ms * kMs);
    EXPECT_LE(safe_at - last, m_ms * kMs + kPeriod);
    EXPECT_EQ(fw.state(), FirmwareState::kSafe);
    EXPECT_FALSE(fw.coils_allowed());
    EXPECT_EQ(fw.dead_man_events(), 1U);
    EXPECT_EQ(fw.drops(), 1U);  // it was Active: the rotor dropped
  }
}

TEST(RigFirmware, DeadManFromReadyIsNoDrop) {
  RigFirmware fw({});
  const std::int64_t end = command(fw, 0, 5 * kMs, false);
  EXPECT_TRUE(fw.tick(end + 21 * kMs));
  EXPECT_EQ(fw.dead_man_events(), 1U);
  EXPECT_EQ(fw.drops(), 0U);
}

TEST(RigFirmware, LeavesSafeOnlyAfterCoilsEnableZeroForTheReactivationTime) {
  RigFirmware fw({});
  std::int64_t t = command(fw, 0, 10 * kMs, true);
  t += 30 * kMs;
  ASSERT_TRUE(fw.tick(t));
  // Commands resume, still asking for the coils: stays Safe however long.
  t = command(fw, t, 500 * kMs, true);
  EXPECT_EQ(fw.state(), FirmwareState::kSafe);
  // 99 ms of CoilsEnable = 0, then CoilsEnable = 1 again: the time starts over.
  t = command(fw, t, 99 * kMs, false);
  EXPECT_EQ(fw.state(), FirmwareState::kSafe);
  t = command(fw, t, kPeriod, true);
  t = command(fw, t, 99 * kMs, false);
  EXPECT_EQ(fw.state(), FirmwareState::kSafe);
  // A gap longer than M while clearing starts it over too.
  t += 25 * kMs;
  (void)fw.tick(t);
  t = command(fw, t, 99 * kMs, false);
  EXPECT_EQ(fw.state(), FirmwareState::kSafe);
  // 100 ms unbroken: Ready, and the next CoilsEnable = 1 is Active.
  t = command(fw, t, 2 * kMs, false);
  EXPECT_EQ(fw.state(), FirmwareState::kReady);
  EXPECT_EQ(fw.reactivations(), 1U);
  fw.on_valid_command(t, true);
  EXPECT_EQ(fw.state(), FirmwareState::kActive);
  EXPECT_EQ(fw.dead_man_events(), 1U);  // the gap in Safe was no second event
}

TEST(RigFirmware, CountsTimeInEachState) {
  RigFirmware fw({});
  (void)fw.tick(0);
  (void)fw.tick(5 * kMs);
  std::int64_t t = command(fw, 5 * kMs, 10 * kMs, true);  // Ready one period, then Active
  t += 40 * kMs;
  ASSERT_TRUE(fw.tick(t));
  (void)fw.tick(t + 7 * kMs);
  EXPECT_EQ(fw.time_in_ns(FirmwareState::kInit), 5 * kMs);
  EXPECT_EQ(fw.time_in_ns(FirmwareState::kReady), kPeriod);
  EXPECT_EQ(fw.time_in_ns(FirmwareState::kSafe), 7 * kMs);
  EXPECT_EQ(fw.time_in_ns(FirmwareState::kActive), t - 5 * kMs - kPeriod);
}

TEST(RigFirmware, RefusesADeadManTheDbcCannotCarry) {
  EXPECT_THROW(RigFirmware({.dead_man_ns = 0}), std::invalid_argument);
  EXPECT_THROW(RigFirmware({.dead_man_ns = 251 * kMs}), std::invalid_argument);
  EXPECT_THROW(RigFirmware({.dead_man_ns = 1'500'000}), std::invalid_argument);
}

}  // namespace
}  // namespace ambd::rigsim
