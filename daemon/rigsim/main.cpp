// amb-rig-sim: the rig firmware emulated on the far side of the rig protocol
// (docs/rig-protocol.md, "amb-rig-sim"): a built-in plant in real time behind the UDP tunnel.
#include <cmath>
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "daemon/rigsim/rigsim_run.hpp"

int main(int argc, char** argv) {
  using namespace ambd;
  CLI::App app{
      "amb-rig-sim: emulates the rig's firmware on the far side of the rig protocol (CAN frames "
      "over the UDP tunnel, cannelloni's format): runs a built-in plant in real time, sends its "
      "samples, status and emergency frames, applies ambd's current commands, goes safe on its "
      "dead-man, and injects bus faults on command. SIGTERM or SIGINT ends it with a JSON "
      "summary on stdout."};
  rigsim::RigSimOptions options;
  std::string variant = "fd";
  std::string listen = "127.0.0.1:20001";
  std::string peer = "127.0.0.1:20000";
  std::string control;
  long dead_man_ms = 20;
  double speed_hz = NAN;
  app.add_option("--plant", options.plant_path, "plant parameter file (config/plants/*.json)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--rate-hz", options.emulator.rate_hz, "control rate [Hz]")
      ->required()
      ->check(CLI::Range(1.0, 100000.0));
  app.add_option("--variant", variant, "the bus: fd (CAN FD) or classic")
      ->check(CLI::IsMember({"fd", "classic"}))
      ->capture_default_str();
  app.add_option("--listen", listen, "where the rig's end listens, HOST:PORT")
      ->capture_default_str();
  app.add_option("--peer", peer, "ambd's end, HOST:PORT")->capture_default_str();
  app.add_option("--dead-man-ms", dead_man_ms,
                 "no valid command this long and the rig goes safe [ms]")
      ->check(CLI::Range(1, 250))
      ->capture_default_str();
  app.add_option("--speed-hz", speed_hz,
                 "impose the rotor speed [Hz] (default: the drive follows ambd's setpoint)")
      ->check(CLI::Range(0.0, 1500.0));
  app.add_option("--motor-accel-hz-per-s", options.emulator.motor_accel_hz_per_s,
                 "the drive's acceleration limit [Hz/s] (0: follows at once)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--bus-voltage-v", options.emulator.bus_voltage_v,
                 "the supply the status frame reports [V]")
      ->check(CLI::Range(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--coil-temperature-c", options.emulator.coil_temperature_c,
                 "the coil temperature the status frame reports [degC]")
      ->check(CLI::Range(-40.0, 200.0))
      ->capture_default_str();
  app.add_option("--faults", options.fault_schedule_path,
                 "bus-fault schedule, JSON {\"faults\": [{\"at_s\", \"kind\", \"periods\", ...}]}")
      ->check(CLI::ExistingFile);
  app.add_option("--control", control,
                 "UDP control port HOST:PORT: each datagram one bus fault (JSON), started at once");
  app.add_option("--seed", options.seed, "the plant's noise seed")->capture_default_str();
  app.add_option("--report", options.report_path, "also write the summary JSON here");
  CLI11_PARSE(app, argc, argv);
  try {
    options.emulator.variant =
        variant == "fd" ? daemon::can::Variant::kFd : daemon::can::Variant::kClassic;
    options.emulator.firmware.dead_man_ns = dead_man_ms * 1'000'000;
    if (!std::isnan(speed_hz)) options.emulator.speed_hz = speed_hz;
    options.link.local = rigsim::parse_endpoint("--listen", listen);
    options.link.peer = rigsim::parse_endpoint("--peer", peer);
    if (!control.empty()) options.control = rigsim::parse_endpoint("--control", control);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amb-rig-sim: %s\n", e.what());
    return 2;
  }
  return rigsim::run_rig_sim(options);
}
