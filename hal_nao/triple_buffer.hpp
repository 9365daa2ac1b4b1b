// A single-producer single-consumer triple buffer: the writer never waits for the reader and
// the reader never waits for the writer, and neither allocates. Used to hand DDS commands to
// the LoLA cycle thread without a lock on the cycle path (issue 3: "no blocking DDS call on
// the cycle path").
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace naostack::lola {

template <class T> class TripleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "TripleBuffer holds plain values");

public:
  // Producer: publishes v as the newest value.
  void write(const T& v)
  {
    buffers_[back_] = v;
    // Swap the back buffer with the middle one and mark it fresh. release: the copy above is
    // visible to the reader that acquires it.
    const uint8_t old = middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndex;
  }

  // Consumer: if a value newer than the last read exists, copies it to out and returns true.
  bool read(T& out)
  {
    if (!(middle_.load(std::memory_order_relaxed) & kFresh)) return false;
    const uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndex;
    out = buffers_[front_];
    return true;
  }

  // Consumer: forgets a value written but not yet read (after a LoLA reconnect a command from
  // before is stale).
  void discard()
  {
    T dummy;
    read(dummy);
  }

private:
  static constexpr uint8_t kFresh = 0x4;
  static constexpr uint8_t kIndex = 0x3;
  std::array<T, 3> buffers_{};
  uint8_t back_ = 0;                // producer only
  uint8_t front_ = 1;               // consumer only
  std::atomic<uint8_t> middle_{2};  // shared
};

}  // namespace naostack::lola
