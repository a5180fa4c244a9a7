// The CAN rig (daemon/rig/can_rig.hpp) through the interfaces a user's rig touches: its UDP
// tunnel on loopback, whose far end here is a plain socket speaking the protocol as rig
// firmware would (FrameTransmitter(Node::kRig), FrameReceiver(Node::kAmbd)) around the sim rig's
// plant, in lock step with the RT loop's periods. Levitation over the frames, then: sensor
// frames stop (held k periods, then stale: the supervisor's sensor-fault path lands), an
// emergency frame (deactivate, the rig's reason), corrupt and replayed frames (counted,
// survived), and the command frames' values.
#include <sys/socket.h>

#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/config/daemon_config.hpp"
#include "daemon/rig/can_codec.hpp"
#include "daemon/rig/can_fields.hpp"
#include "daemon/rig/can_receiver.hpp"
#include "daemon/rig/can_rig.hpp"
#include "daemon/rig/can_transmitter.hpp"
#include "daemon/rig/cannelloni_format.hpp"
#include "daemon/rig/monotonic_clock.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/rig/udp_can_link.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "supervisor/supervisor.hpp"
#include "tests/loopback_udp_peer.hpp"
#include "tests/repo_path.hpp"

namespace ambd::daemon {
namespace {

using can::Field;
using can::index;
using supervisor::OperatorCommand;
using supervisor::Reason;
using supervisor::State;

constexpr auto kVariant = can::Variant::kFd;
constexpr std::uint32_t kStatusId = 0x280;
constexpr std::uint32_t kEmergencyId = 0x090;

std::int64_t now_ns() {
  const timespec t = monotonic_now();
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

// The rig's end of the tunnel: a loopback socket, the protocol's rig-side codec, and the
// protocol's state machine as far as the test needs it (Init, Ready on the first valid command,
// Active while CoilsEnable = 1).
struct FarEnd {
  test::LoopbackUdpPeer socket;
  std::uint16_t ambd_port = 0;
  std::uint8_t datagram_seq = 0;
  can::FrameTransmitter tx{kVariant, can::Node::kRig, 2};
  can::FrameReceiver rx;
  can::FieldValues values{};
  std::uint64_t commands = 0;

  explicit FarEnd(double period_s)
      : rx(can::ReceiverConfig{.variant = kVariant,
                               .from = can::Node::kAmbd,
                               .axes = 2,
                               .control_period_s = period_s,
                               .max_displacement_rate_m_per_s = 1.0,
                               .max_speed_rate_hz_per_s = 100.0}) {
    // Generous: the machine is shared; a period's frames come in microseconds when it is not.
    timeval tv{.tv_sec = 5, .tv_usec = 0};
    ::setsockopt(socket.fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }

  void send(const can::CanFrame* frames, std::size_t n) {
    std::vector<std::uint8_t> out(2048);
    out.resize(can::cannelloni::encode({frames, n}, datagram_seq++, std::span<std::uint8_t>(out)));
    ASSERT_GT(out.size(), 0U);
    socket.send_to(ambd_port, out);
  }
  can::CanFrame sample_frame(const control::Measurement& m) {
    can::put_measurement(m, values);
    std::array<can::CanFrame, can::kMaxFramesPerPeriod> frames{};
    const std::size_t n = tx.encode_period(values, frames);
    EXPECT_EQ(n, 1U);  // FD: one sample frame a period
    return frames[0];
  }
  void send_sample(const control::Measurement& m) {
    const can::CanFrame f = sample_frame(m);
    send(&f, 1);
  }
  can::CanFrame frame_of(std::uint32_t id) {
    can::CanFrame f;
    EXPECT_TRUE(tx.encode(*can::find_layout(kVariant, id), values, f));
    return f;
  }
  void send_status(RigState state) {
    values[index(Field::kState)] = static_cast<double>(state);
    values[index(Field::kDeadManTimeout)] = 0.02;
    values[index(Field::kBusVoltage)] = 48.0;
    values[index(Field::kCoilTemperature)] = 25.0;
    const can::CanFrame f = frame_of(kStatusId);
    send(&f, 1);
  }
  void send_emergency(double reason) {
    values[index(Field::kReason)] = reason;
    values[index(Field::kCoilsOff)] = 1.0;
    values[index(Field::kDeadManTimeout)] = 0.02;
    const can::CanFrame f = frame_of(kEmergencyId);
    send(&f, 1);
  }
  // Waits for ambd's datagram (one command frame on FD) and takes it.
  bool receive_command() {
    const std::vector<std::uint8_t> b = socket.receive();
    if (b.empty()) return false;
    can::cannelloni::DatagramReader reader{std::span<const std::uint8_t>(b)};
    can::CanFrame f;
    bool took = false;
    while (reader.next(f) == can::cannelloni::ReadStatus::kFrame) {
      took = can::accepted(rx.receive(f)) || took;
    }
    if (took) ++commands;
    return took;
  }
  [[nodiscard]] RigCommand command() const { return can::command_from(rx.values()); }
};

struct Bench {
  DaemonConfig config = load_daemon_config(ambd::test::repo_path("config/ambd.json"));
  double period_s = 1.0 / config.loop.rate_hz;
  SimRig plant_rig{std::move(config.plant), period_s};  // the rig's own dynamics, far side
  FarEnd far{period_s};
  std::unique_ptr<CanRig> rig;
  supervisor::Supervisor supervisor{config.supervisor};
  std::unique_ptr<CommandQueue> commands = std::make_unique<CommandQueue>();
  std::unique_ptr<EventQueue> events = std::make_unique<EventQueue>();
  std::unique_ptr<TelemetryRing> telemetry = std::make_unique<TelemetryRing>();
  std::unique_ptr<StatusBox> status = std::make_unique<StatusBox>();
  std::unique_ptr<RtLoop> loop;
  long k = 0;
  bool sensor_frames = true;
  RigState rig_state = RigState::kInit;

  explicit Bench(std::uint32_t hold_periods = 2) {
    auto link = std::make_unique<can::UdpCanLink>(
        can::UdpLinkConfig{.local = {.host = "127.0.0.1", .port = 0},
                           .peer = {.host = "127.0.0.1", .port = far.socket.port}});
    far.ambd_port = link->local_port();
    rig = std::make_unique<CanRig>(
        std::move(link), CanRigConfig{.variant = kVariant,
                                      .axes = 2,
                                      .period_s = period_s,
                                      .hold_periods = hold_periods,
                                      // Wall time, on a shared machine: never the test's trigger.
                                      .heartbeat_timeout_s = 10.0,
                                      .configure_timeout_s = 5.0,
                                      .max_displacement_rate_m_per_s = 1.0,
                                      .max_speed_rate_hz_per_s = 100.0});
    far.send_status(rig_state);
    EXPECT_EQ(rig->configure(), RigStatus::kOk) << rig->why();
    EXPECT_EQ(rig->activate(), RigStatus::kOk);
    loop = std::make_unique<RtLoop>(*rig, *config.controller, supervisor, config.loop,
                                    LoopChannels{*commands, *events, *telemetry, *status});
  }

  // One period in lock step: the rig samples and sends, the loop runs, the rig takes its
  // command and steps its plant by it.
  void step() {
    RigSample s;
    (void)plant_rig.read(s);
    if (sensor_frames) far.send_sample(s.measurement);
    if (k % 100 == 0) far.send_status(rig_state);  // the 10 ms heartbeat at 10 kHz
    if (sensor_frames) {
      EXPECT_TRUE(rig->wait_for_sample(now_ns() + 5'000'000'000));
    }
    loop->period(static_cast<double>(k) * period_s);
    ++k;
    ASSERT_TRUE(far.receive_command()) << "no command frame in period " << k;
    const RigCommand c = far.command();
    rig_state = c.coils_on ? RigState::kActive : RigState::kReady;
    (void)plant_rig.write(c);
  }
  void run_for(double seconds) {
    const long n = std::lround(seconds / period_s);
    for (long i = 0; i < n && !::testing::Test::HasFatalFailure(); ++i) step();
    TelemetryRecord r;
    while (telemetry->try_pop(r)) {
    }
  }
  void levitate() {
    // The rig needs real time unless the config allows otherwise; the test loop is not RT.
    ASSERT_TRUE(commands->try_push(OperatorCommand::levitate(1)));
    run_for(1.0);
    ASSERT_EQ(loop->last_decision().state, State::kLevitated);
  }
};

TEST(CanRig, WithoutRealtimeAHardwareRigRefusesToLevitate) {
  Bench b;
  ASSERT_TRUE(b.commands->try_push(OperatorCommand::levitate(1)));
  b.run_for(0.01);
  EXPECT_EQ(b.loop->last_decision().state, State::kIdle);
  EXPECT_TRUE(b.rig->requires_realtime());
}

struct AllowedBench : Bench {
  explicit AllowedBench(std::uint32_t hold = 2) : Bench(hold) {
    LoopConfig lc = config.loop;
    lc.allow_non_realtime = true;
    loop = std::make_unique<RtLoop>(*rig, *config.controller, supervisor, lc,
                                    LoopChannels{*commands, *events, *telemetry, *status});
  }
};

TEST(CanRig, LevitatesOverTheFramesAndTheCommandsCarryTheLoopsValues) {
  AllowedBench b;
  b.levitate();
  const RigCommand sent = b.loop->last_command();
  const RigCommand got = b.far.command();
  EXPECT_TRUE(got.coils_on);
  for (std::size_t a = 0; a < 2; ++a) {
    EXPECT_NEAR(got.current_ref_A[a], sent.current_ref_A[a], 0.0005 + 1e-12);  // 1 mA per bit
    EXPECT_TRUE(got.axis_coils_on[a]);
  }
  EXPECT_EQ(b.far.commands, static_cast<std::uint64_t>(b.k));  // one per period, none lost
  const RigHealth h = b.rig->health();
  EXPECT_EQ(h.frame_verdicts[static_cast<std::size_t>(can::Verdict::kOk)],
            static_cast<std::uint64_t>(b.k) + static_cast<std::uint64_t>(b.k / 100) + 1);
  EXPECT_EQ(h.held_reads, 0U);
  EXPECT_EQ(b.rig->rig_state(), RigState::kActive);
}

TEST(CanRig, SensorFramesStopHeldForKPeriodsThenStaleAndTheSupervisorLands) {
  AllowedBench b(2);
  b.levitate();
  b.sensor_frames = false;
  b.run_for(2 * b.period_s);  // k = 2 periods: held, still levitated, no bad sample
  EXPECT_EQ(b.rig->health().held_reads, 2U);
  EXPECT_EQ(b.loop->counters().held_samples, 2U);
  EXPECT_EQ(b.loop->counters().bad_samples, 0U);
  EXPECT_EQ(b.loop->last_decision().state, State::kLevitated);
  b.run_for(b.period_s);  // k + 1: stale
  EXPECT_EQ(b.rig->health().stale_reads, 1U);
  EXPECT_EQ(b.loop->counters().bad_samples, 1U);
  // The sensor-fault path: bad samples for bad_sample_dwell_s, then faulted, coils off.
  b.run_for(b.config.supervisor.bad_sample_dwell_s + 2 * b.period_s);
  EXPECT_EQ(b.loop->last_decision().state, State::kFaulted);
  EXPECT_EQ(b.loop->last_decision().latched_trip, Reason::kSensorFault);
  EXPECT_FALSE(b.far.command().coils_on);  // the rig was told
  EXPECT_EQ(b.loop->counters().non_finite_commands, 0U);
}

TEST(CanRig, AnEmergencyFrameDeactivatesWithTheRigsReason) {
  AllowedBench b;
  b.levitate();
  b.far.send_emergency(1.0);  // DeadMan
  b.run_for(2 * b.period_s);
  b.loop->publish_status();
  EXPECT_EQ(b.loop->last_decision().state, State::kFaulted);
  EXPECT_EQ(b.loop->last_decision().latched_trip, Reason::kRigDeactivated);
  EXPECT_TRUE(b.loop->counters().rig_deactivated);
  EXPECT_NE(std::string(b.loop->counters().rig_why).find("dead_man"), std::string::npos)
      << b.loop->counters().rig_why;
  EXPECT_EQ(b.rig->health().emergency_reason, 1);
  EXPECT_EQ(b.rig->health().emergencies, 1U);
  LoopEvent e;
  bool noticed = false;
  while (b.events->try_pop(e)) {
    noticed = noticed || (e.kind == LoopEvent::Kind::kNotice &&
                          e.notice == LoopNotice::kRigEmergency && e.value == 1.0);
  }
  EXPECT_TRUE(noticed);
  EXPECT_FALSE(b.far.command().coils_on);
}

TEST(CanRig, AnEmergencyRepeatedFromBeforeActivationIsNotANewShutDown) {
  AllowedBench b;
  // A rig still safe from an earlier run repeats its emergency until it is re-activated.
  b.far.send_emergency(1.0);
  b.rig_state = RigState::kSafe;
  b.far.send_status(RigState::kSafe);
  b.run_for(0.01);
  b.loop->publish_status();
  EXPECT_FALSE(b.loop->counters().rig_deactivated);
  EXPECT_EQ(b.rig->health().emergencies, 1U);
}

TEST(CanRig, CorruptAndReplayedFramesAreCountedAndSurvived) {
  AllowedBench b;
  b.levitate();
  RigSample s;
  (void)b.plant_rig.read(s);
  const can::CanFrame good = b.far.sample_frame(s.measurement);
  can::CanFrame corrupt = good;
  corrupt.data[10] ^= 0x40;  // a payload bit flipped: the CRC no longer matches
  b.far.send(&corrupt, 1);
  b.far.send(&good, 1);
  b.far.send(&good, 1);  // replayed: the counter did not advance
  b.run_for(0.05);
  const RigHealth h = b.rig->health();
  EXPECT_EQ(h.frame_verdicts[static_cast<std::size_t>(can::Verdict::kCorrupt)], 1U);
  EXPECT_EQ(h.frame_verdicts[static_cast<std::size_t>(can::Verdict::kRepeated)], 1U);
  EXPECT_EQ(b.loop->last_decision().state, State::kLevitated);
  EXPECT_EQ(b.loop->counters().non_finite_commands, 0U);
}

TEST(CanRig, ConfigureFailsNamingTheLinkWhenNoStatusFrameComes) {
  FarEnd far(1e-4);
  auto link = std::make_unique<can::UdpCanLink>(
      can::UdpLinkConfig{.local = {.host = "127.0.0.1", .port = 0},
                         .peer = {.host = "127.0.0.1", .port = far.socket.port}});
  CanRig rig(std::move(link), CanRigConfig{.variant = kVariant, .configure_timeout_s = 0.05});
  EXPECT_EQ(rig.configure(), RigStatus::kError);
  EXPECT_NE(std::string(rig.why()).find("no valid status frame from the rig on udp:"),
            std::string::npos)
      << rig.why();
}

}  // namespace
}  // namespace ambd::daemon
