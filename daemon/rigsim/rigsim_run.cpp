#include "daemon/rigsim/rigsim_run.hpp"

#include <signal.h>
#include <time.h>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "daemon/config/json_reader.hpp"
#include "daemon/config/plant_factory.hpp"
#include "daemon/rig/monotonic_clock.hpp"
#include "daemon/rigsim/control_socket.hpp"
#include "daemon/rigsim/fault_schedule.hpp"

namespace ambd::rigsim {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_stop_signal(int) {
  g_stop = 1;
}

std::int64_t ns_of(const timespec& t) {
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}
timespec timespec_of(std::int64_t ns) {
  return {.tv_sec = static_cast<time_t>(ns / 1'000'000'000),
          .tv_nsec = static_cast<long>(ns % 1'000'000'000)};
}

/// The plant a parameter file describes, its model named in the file: the daemon's factory
/// (daemon/config/plant_factory.hpp), resting on its touchdown bearings.
std::unique_ptr<plant::Plant> load_plant(const std::string& path, std::uint64_t seed,
                                         double period_s) {
  const config::JsonSource file = config::load_json_file(path);
  config::ObjectReader root(file, file.root, "");
  const std::string model = root.choice("model", {"A", "B", "C"});
  nlohmann::json section = {{"model", model}, {"params", std::filesystem::absolute(path).string()}};
  const config::JsonSource source = config::parse_json(section.dump(), path);
  config::ObjectReader reader(source, source.root, "");
  return daemon::make_plant(reader, nullptr, seed, period_s);
}

/// A link that can be opened again on the same port (a bus-off's recovery).
BusFaultStage::LinkFactory link_factory(daemon::can::UdpLinkConfig config) {
  auto bound_port = std::make_shared<std::uint16_t>(config.local.port);
  return [config, bound_port]() mutable -> std::unique_ptr<daemon::can::CanLink> {
    config.local.port = *bound_port;
    auto link = std::make_unique<daemon::can::UdpCanLink>(config);
    *bound_port = link->local_port();
    return link;
  };
}

void write_report(const std::string& path, const nlohmann::ordered_json& summary) {
  std::ofstream out(path);
  out << summary.dump(2) << "\n";
  if (!out) std::fprintf(stderr, "amb-rig-sim: cannot write the report %s\n", path.c_str());
}

}  // namespace

daemon::can::UdpEndpoint parse_endpoint(const std::string& option, const std::string& text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw std::invalid_argument(option + " " + text + ": expected HOST:PORT (127.0.0.1:20000)");
  }
  std::size_t used = 0;
  unsigned long port = 0;
  try {
    port = std::stoul(text.substr(colon + 1), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() - colon - 1 || port > 65535) {
    throw std::invalid_argument(option + " " + text + ": the port must be 0..65535");
  }
  return {text.substr(0, colon), static_cast<std::uint16_t>(port)};
}

int run_rig_sim(const RigSimOptions& options) {
  const double period_s = 1.0 / options.emulator.rate_hz;
  std::unique_ptr<plant::Plant> plant;
  std::vector<ScheduledFault> schedule;
  std::unique_ptr<BusFaultStage> bus;
  std::unique_ptr<ControlSocket> control;
  std::unique_ptr<RigEmulator> emulator;
  try {
    plant = load_plant(options.plant_path, options.seed, period_s);
    if (!options.fault_schedule_path.empty()) {
      schedule = load_fault_schedule(options.fault_schedule_path);
    }
    bus = std::make_unique<BusFaultStage>(options.emulator.variant, link_factory(options.link));
    if (options.control) control = std::make_unique<ControlSocket>(*options.control);
    emulator = std::make_unique<RigEmulator>(std::move(plant), options.emulator, *bus);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amb-rig-sim: %s\n", e.what());
    return 2;
  }

  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);

  std::fprintf(stderr, "amb-rig-sim: %zu axes, %s at %g Hz, dead-man %lld ms, control port %u\n",
               emulator->axes(),
               options.emulator.variant == daemon::can::Variant::kFd ? "CAN FD" : "classic CAN",
               options.emulator.rate_hz,
               static_cast<long long>(options.emulator.firmware.dead_man_ns / 1'000'000),
               control ? control->port() : 0U);

  const auto period_ns = static_cast<std::int64_t>(std::llround(period_s * 1e9));
  // Behind by more than this, the loop gives up the missed periods (counted) rather than run
  // them back to back: the plant's time then lags the wall clock, as a stalled rig's would.
  const std::int64_t max_catch_up_ns = 20 * period_ns;
  std::int64_t start_ns = ns_of(daemon::monotonic_now());
  std::int64_t deadline_ns = start_ns;
  std::uint64_t period = 0;
  std::uint64_t late_periods = 0;
  std::uint64_t skipped_periods = 0;
  std::uint64_t bad_control = 0;
  std::size_t next_scheduled = 0;
  while (g_stop == 0) {
    const timespec deadline = timespec_of(deadline_ns);
    const int r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr);
    if (r == EINTR) continue;
    const std::int64_t now_ns = ns_of(daemon::monotonic_now());
    if (now_ns - deadline_ns > period_ns) ++late_periods;
    if (now_ns - deadline_ns > max_catch_up_ns) {
      const std::int64_t missed = (now_ns - deadline_ns) / period_ns;
      skipped_periods += static_cast<std::uint64_t>(missed);
      deadline_ns += missed * period_ns;
    }
    const double elapsed_s = static_cast<double>(period) * period_s;
    while (next_scheduled < schedule.size() && schedule[next_scheduled].at_s <= elapsed_s) {
      bus->start(schedule[next_scheduled++].fault, period);
    }
    if (control) {
      while (const std::optional<std::string> text = control->poll()) {
        try {
          bus->start(parse_control_datagram(*text), period);
        } catch (const std::exception& e) {
          ++bad_control;
          std::fprintf(stderr, "amb-rig-sim: %s\n", e.what());
        }
      }
    }
    emulator->run_period(period, now_ns);
    ++period;
    deadline_ns += period_ns;
  }

  nlohmann::ordered_json summary = emulator->summary();
  summary["run_s"] = 1e-9 * static_cast<double>(ns_of(daemon::monotonic_now()) - start_ns);
  summary["late_periods"] = late_periods;
  summary["skipped_periods"] = skipped_periods;
  summary["bad_control_datagrams"] = bad_control;
  if (!options.report_path.empty()) write_report(options.report_path, summary);
  std::printf("%s\n", summary.dump().c_str());
  std::fflush(stdout);
  return 0;
}

}  // namespace ambd::rigsim
