#include "daemon/daemon_run.hpp"

#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "control/controllers/compensation_control.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/config/live_param_validation.hpp"
#include "daemon/config/live_params.hpp"
#include "daemon/config/operator_script.hpp"
#include "daemon/config/rig_factory.hpp"
#include "daemon/records/event_log.hpp"
#include "daemon/records/latency_reader.hpp"
#include "daemon/records/live_param_service.hpp"
#include "daemon/records/records.hpp"
#include "daemon/rig/can_rig.hpp"
#include "daemon/rig/command_record_rig.hpp"
#include "daemon/rig/fault_rig.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "daemon/start_check.hpp"
#include "daemon/systemd_notify.hpp"
#include "daemon/terminate_guard.hpp"
#include "daemon/watchdog_thread.hpp"
#include "supervisor/supervisor.hpp"
#include "web/api.hpp"
#include "web/bearer_token.hpp"
#include "web/capture_inbox.hpp"
#include "web/command_inbox.hpp"
#include "web/command_request.hpp"
#include "web/params_api.hpp"
#include "web/static_files.hpp"
#include "web/status_board.hpp"
#include "web/telemetry_thread.hpp"
#include "web/web_server.hpp"

namespace ambd::daemon {
namespace {

using supervisor::EventType;
using supervisor::State;

// journald reads a "<N>" prefix on stderr lines as the priority (sd-daemon(3)).
constexpr const char* kErr = "<3>";
constexpr const char* kWarning = "<4>";
constexpr const char* kInfo = "<6>";

void log(const char* priority, const std::string& text) {
  std::fprintf(stderr, "%sambd: %s\n", priority, text.c_str());
}

std::string fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string us(double s) {
  return std::to_string(static_cast<long>(s * 1e6 + 0.5)) + " us";
}

// The main thread's side of the event queue: one log line per event.
void log_event(const LoopEvent& e, std::uint64_t& overruns_logged) {
  switch (e.kind) {
    case LoopEvent::Kind::kSupervisor: {
      const supervisor::Event& ev = e.event;
      const char* prio = ev.type == EventType::kAlarmRaised                              ? kWarning
                         : ev.type == EventType::kTransition && ev.to == State::kFaulted ? kErr
                                                                                         : kInfo;
      log(prio, supervisor::to_string(ev));
      if (ev.type == EventType::kTransition) {
        log(prio, "state " + std::string(supervisor::to_string(ev.to)));
      }
      return;
    }
    case LoopEvent::Kind::kReply:
      log(e.reply.accepted ? kInfo : kWarning, "command " + supervisor::to_string(e.reply));
      return;
    case LoopEvent::Kind::kRunoutCalibrated:
      log(kInfo, "t=" + std::to_string(e.t_s) + " s runout calibrated at " + fixed(e.speed_hz, 1) +
                     " Hz: its last revolution moved " + fixed(100.0 * e.value, 1) + " %");
      return;
    case LoopEvent::Kind::kRunoutCalibrationUnsettled:
      log(kWarning, "t=" + std::to_string(e.t_s) + " s runout calibration not settled: its last " +
                        "revolution moved " + fixed(100.0 * e.value, 1) +
                        " %; the table in use stays (calibrate longer)");
      return;
    case LoopEvent::Kind::kRunoutCalibrationAborted:
      log(kWarning, "t=" + std::to_string(e.t_s) + " s runout calibration dropped: the " +
                        "supervisor went to " +
                        std::string(supervisor::to_string(static_cast<State>(e.value))));
      return;
    case LoopEvent::Kind::kNotice:
      // Overruns can come in bursts on a loaded machine: log the first few, count the rest.
      if (e.notice == LoopNotice::kOverrun && ++overruns_logged > 10) return;
      log(kWarning, "t=" + std::to_string(e.t_s) + " s: " + std::string(to_string(e.notice)) +
                        (e.notice == LoopNotice::kOverrun ? " by " + us(e.value) : "") +
                        (e.notice == LoopNotice::kRigEmergency
                             ? " (reason " + std::to_string(static_cast<int>(e.value)) + ")"
                             : "") +
                        (e.count > 1 ? " (" + std::to_string(e.count) + " periods)" : ""));
      return;
  }
}

std::string status_line(const LoopStatus& s) {
  return "state " + std::string(supervisor::to_string(s.state)) + ", " + std::to_string(s.periods) +
         " periods, wake-up latency p50 " + us(s.latency_p50_s) + " p99 " + us(s.latency_p99_s) +
         " max " + us(s.latency_max_s) + ", compute mean " + us(s.compute_mean_s) + " max " +
         us(s.compute_max_s) + ", overruns " + std::to_string(s.overruns) + ", telemetry dropped " +
         std::to_string(s.telemetry_dropped) + ", " +
         (s.realtime ? "SCHED_FIFO " + std::to_string(s.priority) : std::string("SCHED_OTHER"));
}

// The web API's server, bound before anything is energised. A config it refuses (a
// non-loopback address without TLS or allow_plain_http, a bad token file) stops the start
// (ConfigError, exit 2); a port that is taken does not: the loop runs without it, and says so.
std::unique_ptr<web::WebServer> make_web_server(const WebConfig& cfg, const std::string& file,
                                                const Records& records,
                                                std::unique_ptr<web::Api>& api,
                                                web::ApiContext context) {
  check_web_config(cfg, file);
  const bool loopback = web::is_loopback_address(cfg.address);
  const bool tls = !cfg.tls_cert_file.empty();
  if (!loopback && !tls) {
    log(kWarning, "web: plain HTTP on " + cfg.address +
                      ": the token and every answer cross "
                      "the network unencrypted");
  }
  const std::filesystem::path token_path = cfg.token_file.empty()
                                               ? records.state_dir() / "web-token"
                                               : std::filesystem::path(cfg.token_file);
  bool created = false;
  context.token = web::load_or_create_token(token_path, &created);
  log(kInfo, "web: token " + token_path.string() + (created ? " (generated)" : ""));
  const bool public_read = cfg.public_read.value_or(loopback);
  context.public_read = public_read;
  context.command_timeout =
      std::chrono::milliseconds(static_cast<long>(cfg.command_timeout_s * 1000.0));
  context.ui_dir = cfg.ui_dir.empty() ? web::default_ui_dir() : std::filesystem::path(cfg.ui_dir);
  log(kInfo, "web: dashboard from " + context.ui_dir.string());
  api = std::make_unique<web::Api>(std::move(context));
  web::ServerLimits limits;
  limits.read_timeout_s = cfg.read_timeout_s;
  try {
    auto server = std::make_unique<web::WebServer>(
        cfg.address, cfg.port, limits, *api,
        web::ServerSecurity{cfg.allowed_origins, cfg.tls_cert_file, cfg.tls_key_file});
    log(kInfo,
        std::string("web: listening on ") + (tls ? "https" : "http") + "://" +
            (cfg.address.find(':') != std::string::npos ? "[" + cfg.address + "]" : cfg.address) +
            ":" + std::to_string(server->port()) + (public_read ? "" : " (reads need the token)"));
    return server;
  } catch (const std::system_error& e) {
    log(kErr, "web: cannot listen on " + cfg.address + ":" + std::to_string(cfg.port) + ": " +
                  e.what() + "; running without the web API");
    return nullptr;
  }
}

// Test only (docs/daemon.md, "Terminate guard"): AMBD_TEST_CRASH=throw|abort|segv makes the
// main thread fail that way once the rotor is levitated, so a test can check through the binary
// that the process still ends with the coils commanded off.
enum class TestCrash { kNone, kThrow, kAbort, kSegv };

TestCrash test_crash_from_env() {
  const char* v = std::getenv("AMBD_TEST_CRASH");
  if (v == nullptr || *v == '\0') return TestCrash::kNone;
  const std::string s(v);
  if (s == "throw") return TestCrash::kThrow;
  if (s == "abort") return TestCrash::kAbort;
  if (s == "segv") return TestCrash::kSegv;
  throw config::ConfigError("AMBD_TEST_CRASH=" + s + ": must be throw, abort or segv (test only)");
}

[[noreturn]] void crash_for_test(TestCrash how) {
  log(kWarning, "AMBD_TEST_CRASH: failing on purpose (test only)");
  switch (how) {
    case TestCrash::kAbort:
      std::abort();
    case TestCrash::kSegv:
      (void)std::raise(SIGSEGV);
      break;
    case TestCrash::kThrow:
    case TestCrash::kNone:
      break;
  }
  throw std::runtime_error("AMBD_TEST_CRASH: an exception out of the main thread");
}

bool coils_off_and_settled(const LoopStatus& s) {
  return !s.coils_on && (s.state == State::kIdle || s.state == State::kFaulted);
}

}  // namespace

int run_daemon(const RunOptions& options) {
  const std::string path =
      options.config_path.empty() ? std::string(kDefaultConfigFile) : options.config_path;
  // Signals are taken synchronously by the main thread (sigtimedwait); every thread (the RT
  // one, the records' capture writer, the web server's) inherits the blocked mask, so they are
  // blocked before the first thread starts and no handler ever runs on the RT thread.
  // SIGHUP (the terminal or ssh session that started a foreground daemon went away) lands
  // like SIGTERM: its default would kill the process with the coils as they were. SIGPIPE
  // (a closed log pipe or socket) is ignored: the write fails with EPIPE instead.
  std::signal(SIGPIPE, SIG_IGN);
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  if (const int err = pthread_sigmask(SIG_BLOCK, &signals, nullptr); err != 0) {
    log(kErr, std::string("pthread_sigmask: ") + std::strerror(err));
    return 1;
  }
  // Everything check-config refuses, refused the same way (exit 2), before anything is
  // built, written or energised.
  check_start(options);
  DaemonConfig cfg = load_daemon_config(path);
  const std::optional<double> duration_s = options.duration_s ? options.duration_s : cfg.duration_s;
  log(kInfo, "config " + path + ": " + (cfg.rig.backend == RigBackend::kCan ? "can" : "sim") +
                 " rig, " + std::to_string(cfg.plant->axes()) + " axes, " +
                 std::to_string(static_cast<long>(cfg.loop.rate_hz)) + " Hz");

  // The records come first: a corrupt counters file or an unwritable directory stops the start
  // (exit 2) before anything is energised.
  apply_directory_overrides(cfg.records, options.log_dir, options.state_dir,
                            std::getenv("LOGS_DIRECTORY"), std::getenv("STATE_DIRECTORY"));
  Records records(cfg.records, cfg.loop.rate_hz, cfg.plant->axis_names(), path);
  log(kInfo, "records: event log " + records.event_log_path().string() + ", state " +
                 records.state_dir().string());

  // Checked now, against the plant and controller, so a bad script stops the start (exit 2).
  const std::vector<config::TimedCommand> script =
      options.script_path.empty()
          ? std::vector<config::TimedCommand>{}
          : load_operator_script(
                options.script_path, *cfg.plant,
                dynamic_cast<const control::CompensationControl*>(cfg.controller.get()));
  const bool script_levitates = std::any_of(
      script.begin(), script.end(),
      [](const config::TimedCommand& c) { return c.kind == config::CommandKind::kLevitate; });
  std::size_t next_script_command = 0;

  // The rotor's calibrated runout, if it was calibrated before (a corrupt or mismatched file
  // stops the start, exit 2). Over a config's runout.table: it was measured on this rig.
  auto* compensation = dynamic_cast<control::CompensationControl*>(cfg.controller.get());
  if (compensation != nullptr && compensation->runout_table().order_count() > 0) {
    if (auto stored = records.stored_runout(compensation->runout_table())) {
      (void)compensation->load_runout_table(*stored);
      log(kInfo, "runout: " + records.runout_path().string() + " loaded");
    } else {
      log(kInfo, "runout: no stored table for this rotor (" + records.runout_path().string() +
                     (compensation->runout_table().valid() ? "), the config's table in use"
                                                           : "); calibrate_runout at a slow roll"));
    }
  }
  const std::vector<std::string> axis_names(cfg.plant->axis_names().begin(),
                                            cfg.plant->axis_names().end());

  // The rig the config names (the sim rig, or the CAN rig over its link), with fault injection
  // around it; the loop faults are spun in real time, so the loop's own clock sees them.
  BuiltRig built = make_rig(cfg, true);
  if (built.faults) {
    log(kWarning, "fault injection enabled: " + std::to_string(cfg.faults.size()) + " fault(s)");
  }
  // Found and checked before anything else starts (the CAN rig: its status frame).
  if (built.base->configure() != RigStatus::kOk) {
    throw config::ConfigError(std::string(built.base->backend()) + " rig: " + built.base->why());
  }
  if (const auto* can_rig = dynamic_cast<const CanRig*>(built.base.get())) {
    log(kInfo, std::string("can rig on ") + can_rig->link().name() + ": rig state " +
                   std::to_string(static_cast<int>(can_rig->rig_state())) + ", dead-man " +
                   fixed(1e3 * can_rig->dead_man_s(), 0) + " ms, hold " +
                   std::to_string(cfg.rig.can->rig.hold_periods) + " periods, paced by " +
                   (cfg.loop.pacing == Pacing::kRig ? "the rig's sensor frames" : "the timer"));
  }
  Rig& inner_rig = built.rig();
  // Outermost, so it records what the loop commanded (a fault rig's amplifier faults act after).
  std::unique_ptr<CommandRecordRig> recorded_rig;
  if (!options.rig_command_record.empty()) {
    try {
      recorded_rig = std::make_unique<CommandRecordRig>(inner_rig, options.rig_command_record);
    } catch (const std::system_error& e) {
      throw config::ConfigError(std::string("--rig-command-record: ") + e.what());
    }
  }
  Rig& rig = recorded_rig ? static_cast<Rig&>(*recorded_rig) : inner_rig;
  supervisor::Supervisor supervisor(cfg.supervisor);
  // The trip latch across a restart: a trip the last run left, or a rotor it left up.
  if (const std::optional<supervisor::Reason> latched = records.restart_latch()) {
    supervisor.start_faulted(*latched);
    log(kWarning, std::string("trip latch: starting in faulted (") +
                      std::string(supervisor::to_string(*latched)) + "): reset to clear it");
  }
  auto commands = std::make_unique<CommandQueue>();
  auto events = std::make_unique<EventQueue>();
  auto telemetry = std::make_unique<TelemetryRing>();
  // Every record again, for the stream's telemetry thread (it drops and counts when full).
  auto fanout = std::make_unique<web::TelemetryFanout>();
  auto status_box = std::make_unique<StatusBox>();
  auto runout_box = std::make_unique<RunoutBox>();
  auto params_box = std::make_unique<LoopParamsBox>();
  // The live parameters: the config's set, then the persisted one over it after the same
  // validation (a set that no longer validates stops the start, exit 2, before any period).
  const config::LiveParamValidator validator(built.plant(), *cfg.controller,
                                             cfg.computation_delay_samples, 1.0 / cfg.loop.rate_hz,
                                             supervisor.schedule());
  LiveParamService params(
      config::live_params_of(*cfg.controller, cfg.loop.limiter, 1.0 / cfg.loop.rate_hz,
                             &cfg.supervisor),
      validator, *params_box,
      [&records](const nlohmann::json& persist, const nlohmann::ordered_json& f) {
        return records.record_param_change(persist, f);
      });
  params.apply_persisted(records.params().params(), records.params().file().string());
  if (params.revision() > 0) log(kInfo, "params: " + records.params().file().string() + " applied");
  web::ParamsApi params_api(params);
  // The web server's side of the channels: its sessions post to the inbox, which this thread
  // drains into the loop's queue, and read the status this thread copies to the board.
  web::CommandInbox inbox;
  web::StatusBoard board(cfg.loop.rate_hz);
  web::CaptureInbox capture_inbox;    // GET /api/v1/capture: windows of the records' ring
  web::HarmonicBoard harmonic_board;  // the telemetry thread's 1x..7x levels for /metrics
  RtLoop loop(rig, *cfg.controller, supervisor, cfg.loop,
              LoopChannels{*commands, *events, *telemetry, *status_box, runout_box.get(),
                           params_box.get()});
  if (options.web_port) cfg.web.port = *options.web_port;
  std::unique_ptr<web::Api> api;
  std::unique_ptr<web::WebServer> server;
  if (cfg.web.enabled) {
    const plant::Plant& plant = built.plant();
    server = make_web_server(
        cfg.web, path, records, api,
        web::ApiContext{
            .inbox = inbox,
            .status = board,
            .event_log = records.event_log_path(),
            .axis_names = axis_names,
            .read_command =
                [&plant, compensation](std::string_view body) {
                  return web::read_command_request(body, plant, compensation);
                },
            .audit = [&records](const nlohmann::ordered_json& f) { records.record_web_command(f); },
            .captures =
                web::CaptureSource{records.log_dir(), &capture_inbox,
                                   cfg.records.trip_capture_s + cfg.records.trip_capture_after_s},
            .theta_schedule = cfg.supervisor.compensation.theta_schedule,
            .params = &params_api,
            .harmonics = &harmonic_board});
  }

  std::unique_ptr<web::TelemetryThread> telemetry_thread;
  if (server) {
    web::WebServer& srv = *server;
    telemetry_thread = std::make_unique<web::TelemetryThread>(
        web::TelemetryStreamConfig{.loop_rate_hz = cfg.loop.rate_hz,
                                   .axis_names = axis_names,
                                   .design = cfg.design_force,
                                   .event_log = records.event_log_path()},
        *fanout, board,
        web::StreamSink{[&srv](web::StreamFrame f) { srv.publish(std::move(f)); },
                        [&srv] { return srv.stream_clients(); }},
        &harmonic_board);
  }

  std::uint32_t next_id = 1;
  if (options.levitate) {
    (void)commands->try_push(supervisor::OperatorCommand::levitate(next_id++));
    log(kInfo, "levitate requested");
  }

  // Before the RT thread (and so destroyed after it): a std::terminate from here on, even the
  // one a joinable std::thread's destructor calls, commands the coils off first.
  TerminateGuard guard(loop, rig);
  const TestCrash test_crash = test_crash_from_env();
  std::atomic<bool> stop{false};
  std::thread rt([&] { loop.run(stop); });
  guard.set_rt_thread(rt.native_handle());
  // "ambd-rt" in ps -L / top -H, and for tests that freeze this one thread.
  (void)pthread_setname_np(rt.native_handle(), "ambd-rt");
  if (server) server->start();  // after the signal mask: it inherits it
  if (telemetry_thread) telemetry_thread->start();
  SystemdNotifier notifier;
  ServiceNotifications service(notifier);
  WatchdogThread watchdog(loop.heartbeat());  // after the signal mask: it inherits it
  bool watchdog_failure_logged = false;
  if (notifier.enabled()) {
    log(kInfo, notifier.watchdog_timeout_s()
                   ? "systemd: notify socket, watchdog " +
                         std::to_string(*notifier.watchdog_timeout_s()) + " s"
                   : std::string("systemd: notify socket, no watchdog"));
  }

  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  bool shutting_down = false;
  Clock::time_point shutdown_at{};
  int exit_code = 0;
  std::uint64_t overruns_logged = 0;
  LoopStatus status{};
  LatencyReader latency(loop.latency_histogram());  // the percentiles, off the RT thread
  const timespec poll{0, 20'000'000};               // 20 ms

  // A finished calibration's table is stored with its event; the rest go to the records as
  // they come.
  auto drain_event = [&](const LoopEvent& e) {
    control::RunoutTable table;
    if (e.kind == LoopEvent::Kind::kRunoutCalibrated && runout_box->try_read(table)) {
      if (records.record_runout_calibration(e, table, axis_names)) {
        log(kInfo, "runout: stored in " + records.runout_path().string());
      }
    } else {
      records.on_event(e);
    }
    if (e.kind == LoopEvent::Kind::kReply) (void)inbox.deliver(e.reply);
    if (e.kind == LoopEvent::Kind::kNotice && e.notice == LoopNotice::kThetaOverrideEnded) {
      params.theta_override_ended(e.value);
    }
  };

  // Everything the loop has sent since the last call: events, telemetry, the newest status.
  auto drain_channels = [&] {
    LoopEvent e;
    while (events->try_pop(e)) {
      log_event(e, overruns_logged);
      drain_event(e);
    }
    TelemetryRecord rec;
    while (telemetry->try_pop(rec)) {
      records.on_telemetry(rec);
      if (telemetry_thread) (void)fanout->try_push(rec);
    }
    if (status_box->try_read(status)) latency.fill(status);
  };

  auto begin_shutdown = [&](const std::string& why) {
    shutting_down = true;
    shutdown_at = Clock::now();
    service.stopping(why);
    inbox.close();  // no operator command after the land
    capture_inbox.close();
    params_api.close();
    log(kInfo, why + ": landing, then exit (waiting at most " +
                   std::to_string(options.land_timeout_s) + " s for idle)");
    if (!coils_off_and_settled(status) || options.levitate || script_levitates) {
      (void)commands->try_push(supervisor::OperatorCommand::land(next_id++));
    }
  };

  for (;;) {
    const int sig = sigtimedwait(&signals, nullptr, &poll);
    const int wait_errno = errno;  // before anything below (logging, sd_notify) can change it
    drain_channels();
    records.after_batch(status);
    board.publish(status, records.counters(), records.health());
    service.update(status);
    if (watchdog.failures() > 0 && !watchdog_failure_logged) {
      watchdog_failure_logged = true;
      log(kWarning, "systemd: a watchdog ping failed (sd_notify); further failures not logged");
    }
    inbox.expire(Clock::now());
    inbox.drain_into(*commands);
    capture_inbox.serve([&](double seconds_s) {
      const double newest_s = records.capture().newest_t_s();
      return records.capture().window(newest_s - seconds_s, newest_s);
    });
    params_api.drain(status.speed_hz, status.coils_on,
                     status.mode == supervisor::ControllerMode::kCompensating);
    if (test_crash != TestCrash::kNone && status.state == State::kLevitated && status.coils_on) {
      crash_for_test(test_crash);
    }

    if (sig == SIGTERM || sig == SIGINT || sig == SIGHUP) {
      const char* name = sig == SIGTERM ? "SIGTERM" : sig == SIGINT ? "SIGINT" : "SIGHUP";
      if (shutting_down) {
        log(kWarning, std::string("second ") + name + ": coils off now");
        exit_code = 1;
        break;
      }
      begin_shutdown(name);
    } else if (sig < 0 && wait_errno != EAGAIN && wait_errno != EINTR) {
      log(kErr, std::string("sigtimedwait: ") + std::strerror(wait_errno));
      exit_code = 1;
      break;
    }
    while (!shutting_down && next_script_command < script.size() &&
           script[next_script_command].t_s <= seconds_since(started)) {
      const config::TimedCommand& c = script[next_script_command++];
      if (c.kind == config::CommandKind::kSetParams) {  // the live parameter path, not the loop's
        const ParamAnswer a =
            params.change({c.params, "script", c.why, false}, status.speed_hz, status.coils_on,
                          status.mode == supervisor::ControllerMode::kCompensating);
        log(a.status == 200 ? kInfo : kWarning,
            "script: set_params " + std::to_string(a.status) + " " + a.body.dump());
        continue;
      }
      const auto command = operator_command(c, next_id++);
      const bool queued = command && commands->try_push(*command);
      log(queued ? kInfo : kWarning,
          "script: " + c.name + (queued ? "" : " not queued (command queue full)"));
    }
    if (!shutting_down && duration_s && seconds_since(started) >= *duration_s) {
      begin_shutdown("duration reached");
    }
    if (shutting_down) {
      // Settled only once the loop has seen the land command (or had nothing to land).
      if (coils_off_and_settled(status) && commands->size() == 0 && status.t_s > 0.0) {
        if (status.state == State::kFaulted) {
          log(kWarning, "stopped in faulted (" +
                            std::string(supervisor::to_string(status.latched_trip)) + ")");
        }
        break;
      }
      if (seconds_since(shutdown_at) > options.land_timeout_s) {
        log(kErr,
            "not idle within " + std::to_string(options.land_timeout_s) + " s: coils off now");
        exit_code = 1;
        break;
      }
    }
  }
  service.stopping(exit_code == 0 ? "exit" : "forced exit");
  inbox.close();  // its answers go to the server's queue, still there
  if (telemetry_thread) telemetry_thread->stop();  // before the server it publishes to
  capture_inbox.close();
  params_api.close();
  if (server) server->stop();
  stop.store(true, std::memory_order_release);
  rt.join();        // the loop opens the coils on its way out
  watchdog.stop();  // pinged through the landing, while the loop ran it
  drain_channels();
  board.publish(status, records.counters(), records.health());
  records.finish(status, exit_code);
  log(kInfo, "stopped: " + status_line(status));
  log(kInfo, exit_code == 0 ? "exit 0" : "exit " + std::to_string(exit_code));
  return exit_code;
}

}  // namespace ambd::daemon
