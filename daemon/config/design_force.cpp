#include "daemon/config/design_force.hpp"

#include <string>

#include "daemon/config/plant_factory.hpp"

namespace ambd::daemon {

std::optional<DesignForce> design_force(const config::ObjectReader& plant_section) {
  const std::string model = plant_section.value().at("model").get<std::string>();
  DesignForce f;
  if (model == "A") {
    f.k_x_N_m.fill(plant_param(plant_section, "k_x"));
    f.k_i_N_A.fill(plant_param(plant_section, "k_i"));
    return f;
  }
  if (model == "C") {
    for (std::size_t a = 0; a < 4; ++a) {
      const std::string plane = a < 2 ? "_A" : "_B";
      f.k_x_N_m[a] = plant_param(plant_section, "k_x" + plane);
      f.k_i_N_A[a] = plant_param(plant_section, "k_i" + plane);
    }
    return f;
  }
  return std::nullopt;
}

}  // namespace ambd::daemon
