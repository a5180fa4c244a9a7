#pragma once
// One message of GET /api/v1/stream (docs/web-api.md, "Stream"): its kind and its text, built
// once on the telemetry thread and shared by every client's send queue (never copied per
// client).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace ambd::web {

/// A client's queue keeps the newest frame of each kind but kEvent (kept in order, bounded).
enum class StreamKind : std::uint8_t {
  kState,
  kSpectrumDisplacement,
  kSpectrumCurrent,
  kSpectrumForceEstimate,
  kSpectrumForcePlant,
  kHarmonics,
  kOrbit,
  kTrace,
  kEvent,
};
inline constexpr std::size_t kStreamKinds = 9;

struct StreamFrame {
  StreamKind kind = StreamKind::kState;
  std::shared_ptr<const std::string> text;  ///< one JSON object, "type" first
};

/// Where the telemetry thread hands its frames (the server's fan-out); any thread.
struct StreamSink {
  std::function<void(StreamFrame)> publish;
  /// Clients connected now: with none the telemetry thread computes nothing.
  std::function<std::size_t()> clients;
};

}  // namespace ambd::web
