#include "daemon/daemon_run.hpp"

#include <pthread.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "control/controllers/compensation_control.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/config/operator_script.hpp"
#include "daemon/records/records.hpp"
#include "daemon/rig/sim_rig.hpp"
#include "daemon/rt/rt_loop.hpp"
#include "daemon/systemd_notify.hpp"
#include "supervisor/supervisor.hpp"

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

const char* notice_text(LoopNotice n) {
  switch (n) {
    case LoopNotice::kNone:
      return "none";
    case LoopNotice::kNonFiniteCommand:
      return "non-finite current command zeroed";
    case LoopNotice::kRigReadFailed:
      return "rig read failed";
    case LoopNotice::kRigWriteFailed:
      return "rig write failed";
    case LoopNotice::kOverrun:
      return "overrun";
  }
  return "?";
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
      log(kWarning, "t=" + std::to_string(e.t_s) + " s: " + notice_text(e.notice) +
                        (e.notice == LoopNotice::kOverrun ? " by " + us(e.value) : ""));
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

bool coils_off_and_settled(const LoopStatus& s) {
  return !s.coils_on && (s.state == State::kIdle || s.state == State::kFaulted);
}

}  // namespace

int run_daemon(const RunOptions& options) {
  const std::string path =
      options.config_path.empty() ? std::string(kDefaultConfigFile) : options.config_path;
  DaemonConfig cfg = load_daemon_config(path);  // ConfigError: nothing energised yet
  const std::optional<double> duration_s = options.duration_s ? options.duration_s : cfg.duration_s;
  log(kInfo, "config " + path + ": sim rig, " + std::to_string(cfg.plant->axes()) + " axes, " +
                 std::to_string(static_cast<long>(cfg.loop.rate_hz)) + " Hz");

  // The records come first: a corrupt counters file or an unwritable directory stops the start
  // (exit 2) before anything is energised.
  apply_directory_overrides(cfg.records, options.log_dir, options.state_dir,
                            std::getenv("LOGS_DIRECTORY"), std::getenv("STATE_DIRECTORY"));
  Records records(cfg.records, cfg.loop.rate_hz, cfg.plant->axes(), path);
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

  SimRigConfig rig_config;
  rig_config.spin_for_loop_faults = true;
  rig_config.delay_samples = cfg.computation_delay_samples;
  SimRig rig(std::move(cfg.plant), 1.0 / cfg.loop.rate_hz, rig_config);
  std::unique_ptr<FaultInjector> faults;
  if (cfg.fault_injection_enabled && !cfg.faults.empty()) {
    faults = std::make_unique<FaultInjector>(cfg.faults, rig.axes(), cfg.seed);
    rig.set_fault_injector(faults.get());
    log(kWarning, "fault injection enabled: " + std::to_string(cfg.faults.size()) + " fault(s)");
  }
  supervisor::Supervisor supervisor(cfg.supervisor);
  auto commands = std::make_unique<CommandQueue>();
  auto events = std::make_unique<EventQueue>();
  auto telemetry = std::make_unique<TelemetryRing>();
  auto status_box = std::make_unique<StatusBox>();
  auto runout_box = std::make_unique<RunoutBox>();
  RtLoop loop(rig, *cfg.controller, supervisor, cfg.loop,
              LoopChannels{*commands, *events, *telemetry, *status_box, runout_box.get()});

  // Signals are taken synchronously by the main thread (sigtimedwait); every thread, the RT
  // one included, inherits the blocked mask, so no handler ever runs on the RT thread.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  if (const int err = pthread_sigmask(SIG_BLOCK, &signals, nullptr); err != 0) {
    log(kErr, std::string("pthread_sigmask: ") + std::strerror(err));
    return 1;
  }

  std::uint32_t next_id = 1;
  if (options.levitate) {
    (void)commands->try_push(supervisor::OperatorCommand::levitate(next_id++));
    log(kInfo, "levitate requested");
  }

  std::atomic<bool> stop{false};
  std::thread rt([&] { loop.run(stop); });
  // "ambd-rt" in ps -L / top -H, and for tests that freeze this one thread.
  (void)pthread_setname_np(rt.native_handle(), "ambd-rt");
  SystemdNotifier notifier;
  ServiceNotifications service(notifier);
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
  const timespec poll{0, 20'000'000};  // 20 ms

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
  };

  auto begin_shutdown = [&](const std::string& why) {
    shutting_down = true;
    shutdown_at = Clock::now();
    service.stopping(why);
    log(kInfo, why + ": landing, then exit (waiting at most " +
                   std::to_string(options.land_timeout_s) + " s for idle)");
    if (!coils_off_and_settled(status) || options.levitate || script_levitates) {
      (void)commands->try_push(supervisor::OperatorCommand::land(next_id++));
    }
  };

  for (;;) {
    const int sig = sigtimedwait(&signals, nullptr, &poll);
    const int wait_errno = errno;  // before anything below (logging, sd_notify) can change it
    LoopEvent e;
    while (events->try_pop(e)) {
      log_event(e, overruns_logged);
      drain_event(e);
    }
    TelemetryRecord rec;
    while (telemetry->try_pop(rec)) records.on_telemetry(rec);
    (void)status_box->try_read(status);
    records.after_batch(status);
    service.update(seconds_since(started), status);

    if (sig == SIGTERM || sig == SIGINT) {
      const char* name = sig == SIGTERM ? "SIGTERM" : "SIGINT";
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
  stop.store(true, std::memory_order_release);
  rt.join();  // the loop opens the coils on its way out
  LoopEvent e;
  while (events->try_pop(e)) {
    log_event(e, overruns_logged);
    drain_event(e);
  }
  TelemetryRecord rec;
  while (telemetry->try_pop(rec)) records.on_telemetry(rec);
  (void)status_box->try_read(status);
  records.finish(status, exit_code);
  log(kInfo, "stopped: " + status_line(status));
  log(kInfo, exit_code == 0 ? "exit 0" : "exit " + std::to_string(exit_code));
  return exit_code;
}

}  // namespace ambd::daemon
