#pragma once
// A latest-value box from one writer thread to one reader thread, wait-free on both sides: a
// triple buffer. The writer fills its private slot and swaps it with the shared middle slot;
// the reader, when the middle slot is fresh, swaps it with its private slot. Neither ever
// waits for the other, and a value is read whole or not at all (no torn reads).
//
// Two uses in ambd today, both from the RT loop out (rt_loop.hpp): StatusBox, the loop's status
// snapshot (written every 10 ms and at stop, polled by the main thread), and RunoutBox, a
// finished runout calibration's table (written once, read by the main thread on the event that
// announces it). Both ends are real-time safe, so a box can carry values into the loop too
// (read once at a period's start, a new value would take effect at a period boundary); no
// gains travel that way yet. Exactly one writer thread and one reader thread: a second of
// either needs its own box.
#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace ambd::daemon {

template <typename T>
class ParamMailbox {
  static_assert(std::is_trivially_copyable_v<T>, "the box copies values by assignment only");

 public:
  ParamMailbox() = default;
  explicit ParamMailbox(const T& initial) { slots_.fill(initial); }
  ParamMailbox(const ParamMailbox&) = delete;
  ParamMailbox& operator=(const ParamMailbox&) = delete;

  /// Writer side, real-time safe: publishes value; a value not yet read is replaced.
  void write(const T& value) noexcept {
    slots_[back_] = value;
    const std::uint8_t previous = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = previous & kIndexMask;
    writes_.fetch_add(1, std::memory_order_relaxed);
  }

  /// Reader side, real-time safe, never blocks: copies the newest value into out and returns
  /// true if one arrived since the last successful try_read(); otherwise leaves out alone.
  bool try_read(T& out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = previous & kIndexMask;
    out = slots_[front_];
    return true;
  }

  /// Reader side: the last value try_read() took (the initial value before any).
  [[nodiscard]] const T& last_read() const noexcept { return slots_[front_]; }

  /// Values written so far (any thread may ask).
  [[nodiscard]] std::uint64_t writes() const noexcept {
    return writes_.load(std::memory_order_relaxed);
  }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;

  // Each slot on its own cache line, so the writer filling one does not slow the reader.
  struct alignas(64) Slot {
    T value{};
  };
  struct Slots {
    std::array<Slot, 3> s{};
    T& operator[](std::uint8_t i) noexcept { return s[i].value; }
    const T& operator[](std::uint8_t i) const noexcept { return s[i].value; }
    void fill(const T& v) noexcept {
      for (auto& x : s) x.value = v;
    }
  };

  Slots slots_{};
  alignas(64) std::atomic<std::uint8_t> middle_{1};  // index of the shared slot | kFresh
  alignas(64) std::uint8_t back_ = 0;                // the writer's slot
  alignas(64) std::uint8_t front_ = 2;               // the reader's slot
  std::atomic<std::uint64_t> writes_{0};
};

}  // namespace ambd::daemon
