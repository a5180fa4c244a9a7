#pragma once
// A supervised scenario (one with "supervisor"): the daemon's own period -- RtLoop::period()
// with its sanity checks, supervisor, controller, limiter -- on a SimRig, driven by the
// simulated clock instead of clock_nanosleep. The scenario's commands become operator commands
// through the loop's command queue, its faults go into a FaultRig around the sim rig (as in
// ambd run), and the loop's events into the report. Loop faults (overrun, stall) are played on the
// simulated clock: RtLoop::record_timing() sees the lateness they add, and the periods they miss
// are held (the plant runs on with the last command).
#include <nlohmann/json.hpp>

#include "daemon/sim/scenario.hpp"
#include "daemon/sim/simulator.hpp"

namespace ambd::sim {

/// Runs s (s.supervised must be set; the rig takes over s.plant). Never throws for a
/// diverging run: it stops and reports !ok.
SimulationResult run_supervised(Scenario& s);

/// The report's "supervised" object (docs/scenario.md).
nlohmann::json supervised_json(const SupervisedSummary& summary);

}  // namespace ambd::sim
