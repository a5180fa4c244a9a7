#include "daemon/config/runout_table_json.hpp"

#include <numbers>

#include "daemon/config/plant_params.hpp"

namespace ambd::config {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

std::optional<ObjectReader> read_runout_section(ObjectReader& controller_section,
                                                std::vector<int>& orders,
                                                control::RunoutEstimatorParams& calibration) {
  std::optional<ObjectReader> runout = controller_section.optional_object("runout");
  if (!runout) return runout;
  orders.clear();
  auto list = runout->array("orders");
  if (list.size() > control::kMaxRunoutOrders) list.fail_here("at most 8 orders");
  for (std::size_t i = 0; i < list.size(); ++i) {
    orders.push_back(static_cast<int>(list.integer(i, 1, control::kMaxRunoutOrder)));
    for (std::size_t j = 0; j < i; ++j) {
      if (orders[j] == orders[i]) list.fail(i, "is listed twice");
    }
  }
  calibration.eps_rad_s = runout->number("calibration_eps_rad_s", calibration.eps_rad_s, kPositive);
  calibration.theta_rad =
      runout->number("calibration_theta_deg", 180.0, Range{-360.0, 360.0}) * kDegToRad;
  calibration.settle_tolerance =
      runout->number("settle_tolerance", calibration.settle_tolerance, Range{1e-6, 1.0});
  if (auto why = control::runout_estimator_problem(calibration); !why.empty()) {
    runout->fail_here(std::string(why));
  }
  return runout;
}

void load_configured_runout_table(std::optional<ObjectReader>& runout,
                                  control::CompensationControl& controller) {
  if (!runout) return;
  if (runout->has("table")) {
    const nlohmann::json& value = runout->raw("table");
    // Inline, or the path of a stored per-rotor table.
    if (value.is_string()) {
      const JsonSource src =
          load_json_file(daemon::resolve_config_path(runout->source(), value.get<std::string>()));
      ObjectReader t(src, src.root, "");
      (void)controller.load_runout_table(read_runout_table(t, controller.runout_table()));
      t.finish();
    } else {
      ObjectReader t(runout->source(), value, runout->pointer() + "/table");
      (void)controller.load_runout_table(read_runout_table(t, controller.runout_table()));
      t.finish();
    }
  }
  runout->finish();
}

control::RunoutTable read_runout_table(ObjectReader& r, const control::RunoutTable& layout) {
  control::RunoutTable table = layout;
  (void)r.string("rotor", "");
  (void)r.string("description", "");
  for (const char* documentation :
       {"source", "axes", "calibrated", "speed_hz", "revolution_change", "format"}) {
    if (r.has(documentation)) (void)r.raw(documentation);
  }
  auto per_axis = r.array("per_axis");
  if (per_axis.size() != layout.axes()) {
    per_axis.fail_here("must list the runout of every axis (" + std::to_string(layout.axes()) +
                       "), got " + std::to_string(per_axis.size()));
  }
  const nlohmann::json& lists = r.value().at("per_axis");
  for (std::size_t a = 0; a < layout.axes(); ++a) {
    ArrayReader harmonics(r.source(), lists.at(a), r.pointer() + "/per_axis/" + std::to_string(a));
    if (harmonics.size() != layout.order_count()) {
      harmonics.fail_here("must list each configured runout order once (" +
                          std::to_string(layout.order_count()) + "), got " +
                          std::to_string(harmonics.size()));
    }
    std::vector<bool> seen(layout.order_count(), false);
    for (std::size_t k = 0; k < harmonics.size(); ++k) {
      ObjectReader h = harmonics.object(k);
      const int order = static_cast<int>(h.integer("order", 1, control::kMaxRunoutOrder));
      const std::size_t i = layout.index_of(order);
      if (i == layout.order_count()) h.fail("order", "is not one of the configured runout orders");
      if (seen[i]) h.fail("order", "is listed twice");
      seen[i] = true;
      const double amplitude = h.number("amplitude_m", Range{0.0, 1e-3});
      const double phase = h.number("phase_deg", Range{-360.0, 360.0});
      h.finish();
      (void)table.set_sine(a, i, amplitude, phase * kDegToRad);
    }
  }
  table.set_valid(true);
  return table;
}

nlohmann::json runout_table_json(const control::RunoutTable& t,
                                 std::span<const std::string> axis_names) {
  nlohmann::json per_axis = nlohmann::json::array();
  for (std::size_t a = 0; a < t.axes(); ++a) {
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < t.order_count(); ++i) {
      nlohmann::json h = nlohmann::json::object();
      h["order"] = t.order(i);
      h["amplitude_m"] = t.amplitude_m(a, i);
      h["phase_deg"] = t.sine_phase_rad(a, i) / kDegToRad;
      list.push_back(std::move(h));
    }
    per_axis.push_back(std::move(list));
  }
  nlohmann::json out = nlohmann::json::object();
  out["axes"] = axis_names;
  out["per_axis"] = std::move(per_axis);
  return out;
}

}  // namespace ambd::config
