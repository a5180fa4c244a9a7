#pragma once
// A rig around a rig that passes every call through: the base of the decorators (the fault
// rig, the command-record rig), which override the calls they change and keep the rest, the
// lifecycle and pacing included, the wrapped rig's.
#include "daemon/rig/rig.hpp"

namespace ambd::daemon {

class ForwardingRig : public Rig {
 public:
  /// Borrows inner; it must outlive this rig.
  explicit ForwardingRig(Rig& inner) noexcept : inner_(inner) {}

  [[nodiscard]] std::size_t axes() const noexcept override { return inner_.axes(); }
  RigStatus configure() noexcept override { return inner_.configure(); }
  RigStatus activate() noexcept override { return inner_.activate(); }
  RigStatus deactivate() noexcept override { return inner_.deactivate(); }
  [[nodiscard]] const char* why() const noexcept override { return inner_.why(); }
  RigStatus read(RigSample& sample) noexcept override { return inner_.read(sample); }
  RigStatus write(const RigCommand& command) noexcept override { return inner_.write(command); }
  [[nodiscard]] RigHealth health() const noexcept override { return inner_.health(); }
  [[nodiscard]] const char* backend() const noexcept override { return inner_.backend(); }
  [[nodiscard]] double time_s() const noexcept override { return inner_.time_s(); }
  [[nodiscard]] bool requires_realtime() const noexcept override {
    return inner_.requires_realtime();
  }
  [[nodiscard]] bool can_pace() const noexcept override { return inner_.can_pace(); }
  bool wait_for_sample(std::int64_t deadline_ns) noexcept override {
    return inner_.wait_for_sample(deadline_ns);
  }

 protected:
  [[nodiscard]] Rig& inner() noexcept { return inner_; }
  [[nodiscard]] const Rig& inner() const noexcept { return inner_; }

 private:
  Rig& inner_;
};

}  // namespace ambd::daemon
