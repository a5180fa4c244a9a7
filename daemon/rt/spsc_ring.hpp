#pragma once
// A bounded single-producer single-consumer ring of fixed-size records, lock-free on both
// sides. try_push() never waits: when the ring is full the record is dropped and counted, so
// the real-time producer is never held up by a slow consumer (telemetry, events).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace ambd::daemon {

template <typename T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>, "records are copied by assignment only");

 public:
  SpscRing() = default;
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  static constexpr std::size_t capacity() noexcept { return N; }

  /// Producer side, real-time safe: appends value, or drops it (and counts) if full.
  bool try_push(const T& value) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= N) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= N) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & (N - 1)] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side, never blocks: takes the oldest record into out; false if empty.
  bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & (N - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Records dropped because the ring was full (any thread may ask).
  [[nodiscard]] std::uint64_t dropped() const noexcept {
    return dropped_.load(std::memory_order_relaxed);
  }
  /// Records pushed and not yet popped; exact only from the producer or consumer thread.
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }

 private:
  std::array<T, N> slots_{};
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next slot to write (producer)
  std::uint64_t tail_cache_ = 0;                    // producer's view of tail_
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next slot to read (consumer)
  std::uint64_t head_cache_ = 0;                    // consumer's view of head_
  alignas(64) std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace ambd::daemon
