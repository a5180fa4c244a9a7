// amb-rig-sim through the protocol, as ambd (or any user's tool) sees it: a UDP tunnel end
// (UdpCanLink) with ambd's transmitter and a receiver of the rig's frames, against the
// emulator's process. The machine these run on is loaded, so nothing here asserts a latency:
// the checks are verdicts, states, the frames' contents and lower bounds on times (a loaded
// machine only lengthens them).
// The codec's headers first: <signal.h> (gtest includes it too) defines si_value, a name
// they use.
#include "daemon/rig/can_fields.hpp"
#include "daemon/rig/can_receiver.hpp"
#include "daemon/rig/can_transmitter.hpp"
#include "daemon/rig/udp_can_link.hpp"
#include "tests/repo_path.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

namespace ambd::daemon::can {
namespace {

using Clock = std::chrono::steady_clock;

std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  (void)::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

void send_control(std::uint16_t port, const std::string& text) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  (void)::sendto(fd, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  ::close(fd);
}

/// amb-rig-sim as a child process; its summary (stdout) read when it is stopped.
class RigSim {
 public:
  RigSim(const std::string& variant, double rate_hz, int dead_man_ms, std::uint16_t listen,
         std::uint16_t peer, std::uint16_t control, const std::string& dir) {
    stdout_path_ = dir + "/rigsim.out";
    std::vector<std::string> args = {AMB_RIG_SIM,
                                     "--plant",
                                     test::repo_path("config/plants/paper_a.json"),
                                     "--rate-hz",
                                     std::to_string(rate_hz),
                                     "--variant",
                                     variant,
                                     "--dead-man-ms",
                                     std::to_string(dead_man_ms),
                                     "--listen",
                                     "127.0.0.1:" + std::to_string(listen),
                                     "--peer",
                                     "127.0.0.1:" + std::to_string(peer),
                                     "--control",
                                     "127.0.0.1:" + std::to_string(control)};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, stdout_path_.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int r = posix_spawn(&pid_, AMB_RIG_SIM, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (r != 0) pid_ = -1;
  }
  ~RigSim() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  [[nodiscard]] bool started() const { return pid_ > 0; }
  /// SIGTERM, the exit code, the summary.
  nlohmann::json stop(int& exit_code) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::ifstream in(stdout_path_);
    std::stringstream text;
    text << in.rdbuf();
    return nlohmann::json::parse(text.str(), nullptr, false);
  }

 private:
  pid_t pid_ = -1;
  std::string stdout_path_;
};

/// ambd's end of the tunnel: commands every period, the rig's frames judged and kept.
class AmbdEnd {
 public:
  AmbdEnd(Variant variant, double rate_hz, std::size_t axes)
      : variant_(variant),
        period_s_(1.0 / rate_hz),
        link_(UdpLinkConfig{.local = {"127.0.0.1", 0}, .peer = {"127.0.0.1", rig_port_}}),
        transmitter_(variant, Node::kAmbd, axes),
        receiver_(ReceiverConfig{.variant = variant,
                                 .from = Node::kRig,
                                 .axes = axes,
                                 .control_period_s = 1.0 / rate_hz,
                                 .max_lost_frames = 2,
                                 // the rotor's fastest motion on a 250 um clearance (pulled
                                 // across it by 3.5 A: 0.27 m/s); a corrupted jump of 1.5 mm
                                 // in a period is far beyond it
                                 .max_displacement_rate_m_per_s = 0.5,
                                 .max_speed_rate_hz_per_s = 1000.0}),
        axes_(axes) {}

  [[nodiscard]] std::uint16_t port() const { return link_.local_port(); }
  [[nodiscard]] std::uint16_t rig_port() const { return rig_port_; }
  [[nodiscard]] const FrameReceiver& receiver() const { return receiver_; }
  [[nodiscard]] const UdpCanLink& link() const { return link_; }

  RigCommand command{};
  bool sending = true;

  [[nodiscard]] std::uint32_t sample_id() const { return variant_ == Variant::kFd ? 0x210 : 0x110; }
  [[nodiscard]] std::uint32_t status_id() const { return variant_ == Variant::kFd ? 0x280 : 0x180; }
  [[nodiscard]] std::uint32_t emergency_id() const {
    return variant_ == Variant::kFd ? 0x090 : 0x080;
  }
  [[nodiscard]] double value(Field f) const { return receiver_.values()[index(f)]; }
  [[nodiscard]] int state() const { return static_cast<int>(std::lround(value(Field::kState))); }
  [[nodiscard]] std::uint64_t emergencies() const {
    return receiver_.accepted_frames(emergency_id());
  }
  /// The longest time between two accepted-or-not sample frames' arrivals [s] since reset.
  double max_sample_gap_s = 0.0;
  std::uint64_t samples_seen = 0;

  /// Runs the end for at most timeout_s (one period per step), until done() is true.
  bool run(
      double timeout_s, const std::function<bool()>& done = [] { return false; }) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    auto next = Clock::now();
    while (Clock::now() < end) {
      ReceivedFrame rf;
      while (link_.receive(rf) == LinkStatus::kOk) {
        (void)receiver_.receive(rf.frame);
        if (rf.frame.id == sample_id()) {
          const double t = 1e-9 * static_cast<double>(rf.rx_time_ns);
          if (samples_seen > 0) max_sample_gap_s = std::max(max_sample_gap_s, t - last_sample_s_);
          last_sample_s_ = t;
          ++samples_seen;
        }
      }
      if (done()) return true;
      if (sending) {
        FieldValues values{};
        put_command(command, axes_, values);
        std::array<CanFrame, kMaxFramesPerPeriod> frames;
        const std::size_t n = transmitter_.encode_period(values, frames);
        for (std::size_t f = 0; f < n; ++f) (void)link_.send(frames[f]);
      }
      next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s_));
      if (next < Clock::now()) next = Clock::now();  // behind (a loaded machine): no burst
      std::this_thread::sleep_until(next);
    }
    return done();
  }
  void reset_gaps() {
    max_sample_gap_s = 0.0;
    samples_seen = 0;
  }

 private:
  Variant variant_;
  double period_s_;
  std::uint16_t rig_port_ = free_udp_port();
  UdpCanLink link_;
  FrameTransmitter transmitter_;
  FrameReceiver receiver_;
  std::size_t axes_;
  double last_sample_s_ = 0.0;
};

struct Counts {
  std::array<std::uint64_t, kVerdictCount> v{};
  static Counts of(const FrameReceiver& r) {
    Counts c;
    for (std::size_t i = 0; i < kVerdictCount; ++i) c.v[i] = r.count(static_cast<Verdict>(i));
    return c;
  }
  [[nodiscard]] std::uint64_t operator[](Verdict verdict) const {
    return v[static_cast<std::size_t>(verdict)];
  }
  Counts operator-(const Counts& o) const {
    Counts c;
    for (std::size_t i = 0; i < kVerdictCount; ++i) c.v[i] = v[i] - o.v[i];
    return c;
  }
  [[nodiscard]] std::string text() const {
    std::string s;
    for (std::size_t i = 0; i < kVerdictCount; ++i) {
      s += std::string(verdict_name(static_cast<Verdict>(i))) + " " + std::to_string(v[i]) + "; ";
    }
    return s;
  }
};

constexpr int kReady = 1;
constexpr int kActive = 2;
constexpr int kSafe = 3;
// paper A's plant (config/plants/paper_a.json): the clearance, and axis 2 is y (gravity -y).
constexpr double kClearanceM = 250e-6;

class RigSimProtocol : public ::testing::Test {
 protected:
  void start(const std::string& variant, double rate_hz, int dead_man_ms) {
    dir_ = (std::filesystem::temp_directory_path() /
            ("rigsim_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    std::filesystem::create_directories(dir_);
    end_ =
        std::make_unique<AmbdEnd>(variant == "fd" ? Variant::kFd : Variant::kClassic, rate_hz, 2);
    control_port_ = free_udp_port();
    sim_ = std::make_unique<RigSim>(variant, rate_hz, dead_man_ms, end_->rig_port(), end_->port(),
                                    control_port_, dir_);
    ASSERT_TRUE(sim_->started());
    // The first samples and status: the emulator is up, in Init (no command yet).
    end_->sending = false;
    ASSERT_TRUE(end_->run(10.0, [&] {
      return end_->samples_seen > 10 && end_->receiver().accepted_frames(end_->status_id()) > 0;
    })) << "no sample and status frames from amb-rig-sim";
    initial_state_ = end_->state();
    end_->sending = true;
  }
  nlohmann::json stop() {
    int code = -1;
    nlohmann::json summary = sim_->stop(code);
    EXPECT_EQ(code, 0);
    EXPECT_TRUE(summary.is_object()) << "no JSON summary on stdout";
    return summary;
  }
  /// Ready, then Active (coils on), tolerating a machine so loaded that the dead-man fired.
  void activate() {
    end_->command.coils_on = false;
    ASSERT_TRUE(end_->run(20.0, [&] { return end_->state() == kReady; }))
        << "state " << end_->state();
    end_->command.coils_on = true;
    ASSERT_TRUE(end_->run(10.0, [&] { return end_->state() == kActive; }))
        << "state " << end_->state();
  }
  void fault(const std::string& json) { send_control(control_port_, json); }

  std::string dir_;
  std::unique_ptr<AmbdEnd> end_;
  std::unique_ptr<RigSim> sim_;
  std::uint16_t control_port_ = 0;
  int initial_state_ = -1;
};

TEST_F(RigSimProtocol, AnswersWithSamplesEveryPeriodAndFollowsTheCommandsState) {
  start("fd", 2000.0, 250);
  EXPECT_EQ(initial_state_, 0) << "Init before any command";
  const Counts before = Counts::of(end_->receiver());
  activate();
  end_->reset_gaps();
  const auto t0 = Clock::now();
  end_->run(0.5);
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
  // Samples every period: not fewer than a third of the periods on a loaded machine, never more.
  EXPECT_GT(static_cast<double>(end_->samples_seen), elapsed_s * 2000.0 / 3.0);
  EXPECT_LT(static_cast<double>(end_->samples_seen), elapsed_s * 2000.0 * 1.1 + 50);
  const Counts d = Counts::of(end_->receiver()) - before;
  EXPECT_EQ(d[Verdict::kCorrupt] + d[Verdict::kRepeated] + d[Verdict::kImplausible] +
                d[Verdict::kOutOfRange] + d[Verdict::kUnknown],
            0U)
      << d.text();
  EXPECT_EQ(end_->value(Field::kDeadManTimeout), 0.25);  // the rig's M, in every status
  EXPECT_EQ(end_->emergencies(), 0U);
  // The measured current follows the command's with the coils on (the amplifier's lag).
  end_->command.current_ref_A = {1.0, 1.0, 0, 0};
  EXPECT_TRUE(end_->run(5.0, [&] { return end_->value(Field::kCurrent1) > 0.9; }))
      << "current " << end_->value(Field::kCurrent1);
  end_->command.coils_on = false;  // CoilsEnable = 0: Ready, no current
  EXPECT_TRUE(end_->run(5.0, [&] {
    return end_->state() == kReady && std::abs(end_->value(Field::kCurrent1)) < 0.05;
  }));
  const nlohmann::json s = stop();
  EXPECT_EQ(s["frames_received"]["corrupt"], 0);
  EXPECT_GT(s["frames_received"]["ok"].get<int>(), 100);
  EXPECT_GT(s["frames_sent"]["FdRigSample"].get<int>(), 100);
  EXPECT_GT(s["time_in_state_s"]["active"].get<double>(), 0.4);
  EXPECT_EQ(s["dead_man_events"], 0);
}

// The rotor held against the top ring by a constant current, then the commands stop: the
// rig's dead-man switches the coils off and the rotor falls onto the bottom ring.
TEST_F(RigSimProtocol, DeadManDropsTheRotorAndSaysSoInItsEmergencyFrame) {
  constexpr int kDeadManMs = 50;
  start("fd", 2000.0, kDeadManMs);
  activate();
  end_->command.current_ref_A = {0.0, 3.5, 0, 0};  // > (m g + k_x c) / k_i = 2.3 A: lifts it
  ASSERT_TRUE(
      end_->run(10.0, [&] { return end_->value(Field::kDisplacement2) > 0.9 * kClearanceM; }))
      << "y " << end_->value(Field::kDisplacement2);
  ASSERT_EQ(end_->emergencies(), 0U) << "the dead-man fired while commands came (a stall?)";
  const auto stopped = Clock::now();
  end_->sending = false;
  ASSERT_TRUE(end_->run(10.0, [&] { return end_->emergencies() > 0; }));
  // Not before M (the upper bound, M + one period, is RigFirmware's test: no latency here).
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - stopped).count(), kDeadManMs * 1e-3);
  EXPECT_EQ(end_->value(Field::kReason), 1.0);  // DeadMan
  EXPECT_EQ(end_->value(Field::kCoilsOff), 1.0);
  EXPECT_DOUBLE_EQ(end_->value(Field::kDeadManTimeout), kDeadManMs * 1e-3);
  // On the bottom touchdown ring, the coils' current gone, Safe in the status.
  EXPECT_TRUE(end_->run(5.0,
                        [&] {
                          return end_->value(Field::kDisplacement2) < -0.9 * kClearanceM &&
                                 end_->state() == kSafe;
                        }))
      << "y " << end_->value(Field::kDisplacement2) << " state " << end_->state();
  EXPECT_LT(std::abs(end_->value(Field::kCurrent2)), 0.05);
  // The emergency frame repeats every 10 ms while Safe.
  const std::uint64_t seen = end_->emergencies();
  end_->run(0.3);
  EXPECT_GE(end_->emergencies(), seen + 3);
  const nlohmann::json s = stop();
  EXPECT_EQ(s["dead_man_events"], 1);
  EXPECT_EQ(s["drops"], 1);
  EXPECT_GE(s["touchdowns"].get<int>(), 1);
  EXPECT_GT(s["frames_sent"]["FdRigEmergency"].get<int>(), 3);
}

TEST_F(RigSimProtocol, NoReactivationWithout100msOfCoilsEnableZero) {
  start("classic", 1000.0, 20);
  activate();
  end_->sending = false;
  ASSERT_TRUE(end_->run(10.0, [&] { return end_->state() == kSafe; }));
  // Commands again, still asking for the coils: Safe stays.
  end_->sending = true;
  end_->command.coils_on = true;
  end_->run(0.4);
  EXPECT_EQ(end_->state(), kSafe);
  // CoilsEnable = 0: Ready, not before 100 ms of it.
  end_->command.coils_on = false;
  const auto cleared = Clock::now();
  ASSERT_TRUE(end_->run(20.0, [&] { return end_->state() == kReady; }));
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - cleared).count(), 0.1);
  end_->command.coils_on = true;
  EXPECT_TRUE(end_->run(10.0, [&] { return end_->state() == kActive; }));
  const nlohmann::json s = stop();
  EXPECT_GE(s["reactivations"].get<int>(), 1);
  EXPECT_GT(s["frames_sent"]["RigEmergency"].get<int>(), 0);
}

// Each bus fault as a receiver at ambd's end judges it. Ready, with a long dead-man so that a
// loaded machine's stalls do not make the rig go safe between faults.
TEST_F(RigSimProtocol, EachBusFaultIsSeenAsItsVerdict) {
  start("fd", 2000.0, 250);
  end_->command.coils_on = false;
  ASSERT_TRUE(end_->run(20.0, [&] { return end_->state() == kReady; }));
  // Runs a fault and returns what the receiver made of the frames since.
  const auto with_fault = [&](const std::string& json, double settle_s) {
    end_->run(0.05);
    end_->reset_gaps();
    const Counts before = Counts::of(end_->receiver());
    fault(json);
    end_->run(settle_s);
    return Counts::of(end_->receiver()) - before;
  };
  Counts d = with_fault(R"({"kind": "drop", "periods": 1})", 0.3);
  EXPECT_GE(d[Verdict::kMissing], 1U) << "drop 1: " << d.text();
  EXPECT_EQ(d[Verdict::kWrongSequence], 0U) << "drop 1: " << d.text();
  d = with_fault(R"({"kind": "drop", "periods": 10})", 0.3);
  EXPECT_GE(d[Verdict::kWrongSequence], 1U) << "drop 10: " << d.text();
  d = with_fault(R"({"kind": "duplicate", "periods": 5})", 0.3);
  EXPECT_GE(d[Verdict::kRepeated], 5U) << "duplicate: " << d.text();
  d = with_fault(R"({"kind": "reorder", "periods": 4})", 0.3);
  EXPECT_GE(d[Verdict::kWrongSequence], 1U) << "reorder: " << d.text();
  EXPECT_GE(d[Verdict::kMissing], 1U) << "reorder: " << d.text();
  d = with_fault(R"({"kind": "corrupt_crc", "periods": 3})", 0.3);
  EXPECT_GE(d[Verdict::kCorrupt], 3U) << "corrupt_crc: " << d.text();
  d = with_fault(R"({"kind": "corrupt_recomputed_crc", "periods": 3, "jump_m": 1.5e-3})", 0.3);
  EXPECT_GE(d[Verdict::kImplausible], 3U) << "corrupt_recomputed_crc: " << d.text();
  EXPECT_EQ(d[Verdict::kCorrupt], 0U) << "corrupt_recomputed_crc: " << d.text();
  d = with_fault(R"({"kind": "flood", "periods": 10, "flood_frames": 8})", 0.3);
  EXPECT_GE(d[Verdict::kUnknown], 80U) << "flood: " << d.text();
  EXPECT_GT(d[Verdict::kOk], 10U) << "flood: the samples go on: " << d.text();
  // A delay keeps the order: nothing rejected, and a gap at least as long as the delay. The
  // gap is timed when this end reads the frames, and a stalled test process reads the frames
  // before and after the gap at once: up to three tries to see it.
  const auto gap_seen = [&](const std::string& json, double min_gap_s, Verdict expected,
                            bool expect_rejection) {
    for (int attempt = 0; attempt < 3; ++attempt) {
      const Counts c = with_fault(json, 0.5);
      const std::uint64_t rejected =
          c[Verdict::kRepeated] + c[Verdict::kWrongSequence] + c[Verdict::kCorrupt];
      if (expect_rejection) {
        EXPECT_GE(c[expected], 1U) << json << ": " << c.text();
      } else {
        EXPECT_EQ(rejected, 0U) << json << ": " << c.text();
      }
      if (end_->max_sample_gap_s >= min_gap_s) return true;
    }
    return false;
  };
  EXPECT_TRUE(
      gap_seen(R"({"kind": "delay", "periods": 20, "delay_s": 0.08})", 0.07, Verdict::kOk, false))
      << "delay: no gap";
  // The counters advanced while nothing was sent: a jump. 200 periods are 100 ms, less the
  // bursts in which a late emulator catches up.
  EXPECT_TRUE(
      gap_seen(R"({"kind": "stop_sending", "periods": 200})", 0.03, Verdict::kWrongSequence, true))
      << "stop_sending: no gap";
  const nlohmann::json s = stop();
  for (const char* kind : {"drop", "duplicate", "reorder", "corrupt_crc", "corrupt_recomputed_crc",
                           "flood", "delay", "stop_sending"}) {
    EXPECT_TRUE(s["faults"].contains(kind)) << kind;
  }
}

// Bus-off: the rig's node leaves the bus; nothing arrives, ambd's sends fail (the tunnel's
// far port is closed), the rig's dead-man acts, and when the rig is back its emergency
// frame says why and its frames' counters have jumped.
TEST_F(RigSimProtocol, BusOffSilencesTheRigAndItsDeadManActs) {
  start("fd", 2000.0, 20);
  activate();
  const Counts before = Counts::of(end_->receiver());
  const auto link_errors = [&] {
    return end_->link().health().send_errors + end_->link().health().receive_errors;
  };
  const std::uint64_t errors = link_errors();
  fault(R"({"kind": "bus_off", "periods": 600})");  // 300 ms
  ASSERT_TRUE(end_->run(20.0, [&] { return end_->emergencies() > 0; }));
  EXPECT_EQ(end_->value(Field::kReason), 1.0);
  EXPECT_GE(end_->max_sample_gap_s, 0.25);
  // The closed port's ICMP answer: ECONNREFUSED on the link's next send or receive.
  EXPECT_GT(link_errors(), errors) << "ambd's end saw no failure";
  const Counts d = Counts::of(end_->receiver()) - before;
  EXPECT_GE(d[Verdict::kWrongSequence], 1U) << d.text();
  const nlohmann::json s = stop();
  EXPECT_EQ(s["faults"]["bus_off"]["started"], 1);
  EXPECT_EQ(s["drops"], 1);
}

}  // namespace
}  // namespace ambd::daemon::can
