#pragma once
// A plant linearised for analysis (frequency responses, loop design, stability checks):
// continuous state space from the coil current references to the sensed displacements.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ambd::plant {

/// x' = A x + B u, y = C x + D u. Inputs are the amplifier current references [A] in axis
/// order, outputs the displacements the sensors see [m] (without runout and noise), in axis
/// order. Analysis time only: dynamic sizes, allocates.
struct LinearModel {
  Eigen::MatrixXd a;
  Eigen::MatrixXd b;
  Eigen::MatrixXd c;
  Eigen::MatrixXd d;
  std::vector<std::string> state_names;   ///< with units, e.g. "x [m]", "i_x [A]"
  std::vector<std::string> input_names;   ///< "i_ref_<axis> [A]"
  std::vector<std::string> output_names;  ///< "<axis> [m]"
};

/// A plant that can give its linearisation. Implemented by the built-in plants next to
/// Plant; analysis code reaches it with dynamic_cast<const Linearisable*>(&plant).
class Linearisable {
 public:
  virtual ~Linearisable() = default;
  /// Analysis time (allocates). The linearisation about the centred rotor at speed_hz, with
  /// the amplifier lag and without contact, gravity, unbalance, runout, noise or limits.
  [[nodiscard]] virtual LinearModel linearised(double speed_hz) const = 0;
};

}  // namespace ambd::plant
