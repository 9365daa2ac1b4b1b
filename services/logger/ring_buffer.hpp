// The logger's in-memory buffer (paper §4.1: "Everything was buffered in memory"; 600 MB there):
// a byte ring of variable-size records, many producers (the DDS receive threads), one consumer
// (the idle-priority writer thread).
//
// Producers never block and never allocate: reserve() is a compare-and-swap on the head, then
// the producer fills its slot and commit()s it; when the ring has no room reserve() fails at
// once and the caller counts a drop. The consumer reads committed records oldest first and
// zeroes what it consumed, so any slot a producer reserves reads "not committed" until it is.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>

namespace naostack::logger {

class RecordRing {
public:
  // capacity_bytes is rounded up to a multiple of 8. The memory is mapped and its pages made
  // present (no page faults on the real-time side later): by a thread of its own where the
  // kernel can populate pages without touching their content (MADV_POPULATE_WRITE, Linux 5.14),
  // so a restarted logger is ready at once and not after 600 MB of page faults (issue 20: a
  // killed logger back within 2 s); else up front (MAP_POPULATE). Throws std::runtime_error if
  // it cannot be mapped.
  explicit RecordRing(size_t capacity_bytes);
  ~RecordRing();
  RecordRing(const RecordRing&) = delete;
  RecordRing& operator=(const RecordRing&) = delete;

  struct Slot {
    uint8_t* data = nullptr;  // payload_bytes writable bytes (8-byte aligned)
    uint32_t payload_bytes = 0;
    uint64_t pos = 0;  // where the slot's header is (internal)
  };

  // Producer side, any thread. False when there is no room (or payload too large).
  bool reserve(uint32_t payload_bytes, Slot& slot);
  void commit(const Slot& slot);
  // Gives the slot back unused (the consumer skips it).
  void cancel(const Slot& slot);

  // Consumer side, one thread. The oldest record if it is committed, else nullptr (empty, or
  // the oldest slot is still being filled).
  const uint8_t* peek(uint32_t& payload_bytes);
  // Releases the record peek() returned.
  void pop();

  size_t capacity() const { return cap_; }
  size_t used() const
  {
    return static_cast<size_t>(head_.load(std::memory_order_relaxed) - tail_.load(std::memory_order_relaxed));
  }
  // The largest payload reserve() can ever accept.
  uint32_t max_payload() const;

private:
  struct Header {
    uint32_t payload;  // payload bytes; the slot is 8 + payload rounded up to 8
    uint32_t state;    // 0 empty/being filled, 1 committed, 2 skip (padding or cancelled)
  };
  static constexpr uint32_t kEmpty = 0, kCommitted = 1, kSkip = 2;

  uint8_t* base_ = nullptr;
  size_t cap_ = 0;
  std::thread populate_;
  std::atomic<bool> stop_populate_{false};
  alignas(64) std::atomic<uint64_t> head_{0};  // next free byte (monotonic)
  alignas(64) std::atomic<uint64_t> tail_{0};  // oldest unconsumed byte (monotonic)
  uint64_t peeked_size_ = 0;
};

}  // namespace naostack::logger
