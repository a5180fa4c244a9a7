#include "daemon/rigsim/fault_schedule.hpp"

#include <algorithm>

namespace ambd::rigsim {

BusFault read_bus_fault(config::ObjectReader& reader) {
  BusFault f;
  std::vector<std::string> kinds;
  for (std::size_t k = 0; k < kBusFaultKindCount; ++k) {
    kinds.emplace_back(fault_name(static_cast<BusFaultKind>(k)));
  }
  f.kind = *fault_kind_named(reader.choice("kind", kinds));
  f.periods = static_cast<std::uint64_t>(reader.integer("periods", 1, 1, 10'000'000));
  f.delay_s = reader.number("delay_s", f.delay_s, {1e-6, 10.0});
  f.jump_m = reader.number("jump_m", f.jump_m, {-3e-3, 3e-3});
  f.flood_frames =
      static_cast<std::uint32_t>(reader.integer("flood_frames", f.flood_frames, 1, 64));
  // Below 0x080, the protocol's first identifier: the flood wins arbitration over every frame.
  f.flood_id = static_cast<std::uint32_t>(reader.integer("flood_id", f.flood_id, 0, 0x07F));
  reader.finish();
  return f;
}

std::vector<ScheduledFault> load_fault_schedule(const std::string& path) {
  const config::JsonSource source = config::load_json_file(path);
  config::ObjectReader root(source, source.root, "");
  const config::ArrayReader list = root.array("faults");
  root.finish();
  std::vector<ScheduledFault> schedule;
  for (std::size_t i = 0; i < list.size(); ++i) {
    config::ObjectReader item = list.object(i);
    ScheduledFault s;
    s.at_s = item.number("at_s", config::kNonNegative);
    s.fault = read_bus_fault(item);
    schedule.push_back(s);
  }
  std::stable_sort(
      schedule.begin(), schedule.end(),
      [](const ScheduledFault& a, const ScheduledFault& b) { return a.at_s < b.at_s; });
  return schedule;
}

BusFault parse_control_datagram(const std::string& text) {
  const config::JsonSource source = config::parse_json(text, "control datagram");
  config::ObjectReader reader(source, source.root, "");
  return read_bus_fault(reader);
}

}  // namespace ambd::rigsim
