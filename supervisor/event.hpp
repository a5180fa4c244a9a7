#pragma once
// What the supervisor reports when something happened: fixed-size records, no strings, so the
// real-time loop can push them into the daemon's event queue; to_string() is for the logger.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "supervisor/reason.hpp"
#include "supervisor/state.hpp"

namespace ambd::supervisor {

enum class EventType : std::uint8_t {
  kTransition,       ///< from -> to, reason = the table's event
  kAlarmRaised,      ///< reason = the alarm's subject
  kAlarmCleared,     ///< reason = the alarm's subject
  kCommandAccepted,  ///< a command that changes no state (set_speed)
  kCommandRefused,   ///< reason = why
};

struct Event {
  double t_s = 0.0;
  EventType type = EventType::kTransition;
  Reason reason = Reason::kNone;
  State from = State::kIdle;
  State to = State::kIdle;
  Reason command = Reason::kNone;  ///< the operator command behind it, if any
  /// One figure that explains it: the displacement as a fraction of the clearance (zones,
  /// levitation timeout), the speed [Hz] (speed, divergence, retry, set_speed), the dwell [s]
  /// (saturation, bad sample), the streak (overrun); 0 otherwise.
  double value = 0.0;
};

[[nodiscard]] std::string_view to_string(EventType type) noexcept;
/// Not real-time safe (allocates): one line for the log.
[[nodiscard]] std::string to_string(const Event& event);

/// The events of one period. Fixed capacity; a full list drops and counts.
class EventList {
 public:
  static constexpr std::size_t kCapacity = 8;

  void push(const Event& e) noexcept {
    if (size_ < kCapacity) {
      events_[size_++] = e;
    } else {
      ++dropped_;
    }
  }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] std::size_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] const Event& operator[](std::size_t i) const noexcept { return events_[i]; }
  [[nodiscard]] const Event* begin() const noexcept { return events_.data(); }
  [[nodiscard]] const Event* end() const noexcept { return events_.data() + size_; }

 private:
  std::array<Event, kCapacity> events_{};
  std::size_t size_ = 0;
  std::size_t dropped_ = 0;
};

}  // namespace ambd::supervisor
