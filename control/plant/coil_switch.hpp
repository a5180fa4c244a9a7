#pragma once
// A plant whose bearing coils can be switched off axis by axis. For a bearing whose bias flux
// comes from a bias current in its coils (models A and C), an axis with its amplifiers
// disabled carries neither bias nor control current: its magnetic force, the negative
// stiffness k_x d included, vanishes. The sim rig (daemon/rig/sim_rig.hpp) reaches it with
// dynamic_cast from a plant::Plant; a plant without it (model B: the permanent magnet's bias
// stays) only loses the coil current.
#include <array>

#include "control/dsp/axes.hpp"

namespace ambd::plant {

class CoilSwitch {
 public:
  virtual ~CoilSwitch() = default;
  /// Real-time safe: which axes' coils are energised from the next step on (axes past the
  /// plant's are ignored). An axis switched off has no magnetic force (k_x d + k_i i = 0)
  /// and its coil current is zero.
  virtual void set_coils_energised(const std::array<bool, control::kMaxAxes>& on) noexcept = 0;
};

}  // namespace ambd::plant
