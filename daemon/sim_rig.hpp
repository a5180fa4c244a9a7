#pragma once
// The sim rig: the built-in plant behind the Rig interface, stepped once per control period
// (with its own sub-steps). read() samples the sensors; write() holds the command over the
// next period and advances the plant by it, so the command computed from sample k acts between
// samples k and k+1 (no extra computation delay, as a rig that samples at the period start).
#include <memory>

#include "control/plant/plant.hpp"
#include "daemon/rig.hpp"

namespace ambd::daemon {

class SimRig final : public Rig {
 public:
  SimRig(std::unique_ptr<plant::Plant> plant, double period_s);

  [[nodiscard]] std::size_t axes() const noexcept override { return plant_->axes(); }
  RigStatus read(RigSample& sample) noexcept override;
  RigStatus write(const RigCommand& command) noexcept override;
  [[nodiscard]] RigHealth health() const noexcept override { return health_; }
  [[nodiscard]] const char* backend() const noexcept override { return "sim"; }

  [[nodiscard]] const plant::Plant& plant() const noexcept { return *plant_; }

 private:
  std::unique_ptr<plant::Plant> plant_;
  double period_s_;
  std::uint64_t seq_ = 0;
  RigHealth health_{};
};

}  // namespace ambd::daemon
