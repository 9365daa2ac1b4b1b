#include "services/logger/ring_buffer.hpp"

#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace naostack::logger {
namespace {

// MADV_POPULATE_WRITE (Linux 5.14): fault pages in writable without changing what they hold,
// so it may run while the ring is in use. Debian 12's glibc headers may not name it.
#ifdef MADV_POPULATE_WRITE
constexpr int kPopulateWrite = MADV_POPULATE_WRITE;
#else
constexpr int kPopulateWrite = 23;
#endif

uint32_t* state_of(uint8_t* hdr)
{
  return reinterpret_cast<uint32_t*>(hdr + 4);
}
uint32_t load_state(uint8_t* hdr)
{
  return std::atomic_ref<uint32_t>(*state_of(hdr)).load(std::memory_order_acquire);
}
uint32_t slot_size(uint32_t payload)
{
  return (8u + payload + 7u) & ~7u;
}
void store_state(uint8_t* hdr, uint32_t v)
{
  std::atomic_ref<uint32_t>(*state_of(hdr)).store(v, std::memory_order_release);
}

}  // namespace

RecordRing::RecordRing(size_t capacity_bytes)
{
  cap_ = (capacity_bytes + 7) & ~size_t{7};
  if (cap_ < 64) {
    throw std::runtime_error("logger buffer of " + std::to_string(capacity_bytes) + " bytes is too small");
  }
  auto map = [this](int flags) {
    void* p = mmap(nullptr, cap_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | flags, -1, 0);
    if (p == MAP_FAILED) {
      throw std::runtime_error("logger buffer: cannot map " + std::to_string(cap_) + " bytes: " + std::strerror(errno));
    }
    return static_cast<uint8_t*>(p);
  };
  base_ = map(0);
  // Populating a first chunk tells whether the kernel can do it in the background.
  constexpr size_t kChunk = size_t{16} << 20;
  const size_t first = cap_ < kChunk ? cap_ : kChunk;
  if (madvise(base_, first, kPopulateWrite) != 0) {
    // An older kernel: all pages up front (MAP_POPULATE), as before.
    munmap(base_, cap_);
    base_ = map(MAP_POPULATE);
    return;
  }
  if (first == cap_) return;
  populate_ = std::thread([this, first] {
    for (size_t off = first; off < cap_ && !stop_populate_.load(std::memory_order_relaxed); off += kChunk) {
      const size_t n = cap_ - off < kChunk ? cap_ - off : kChunk;
      if (madvise(base_ + off, n, kPopulateWrite) != 0) break;  // the pages fault in on first use instead
    }
  });
}

RecordRing::~RecordRing()
{
  stop_populate_ = true;
  if (populate_.joinable()) populate_.join();
  if (base_) munmap(base_, cap_);
}

uint32_t RecordRing::max_payload() const
{
  // A slot never wraps, and a padded reservation must still fit: half the ring is always safe.
  const size_t m = cap_ / 2 - sizeof(Header);
  return m > 0xFFFFFF00u ? 0xFFFFFF00u : static_cast<uint32_t>(m);
}

bool RecordRing::reserve(uint32_t payload_bytes, Slot& slot)
{
  if (payload_bytes > max_payload()) return false;
  const uint64_t need = (sizeof(Header) + payload_bytes + 7) & ~uint64_t{7};
  uint64_t h = head_.load(std::memory_order_relaxed);
  uint64_t pad = 0;
  for (;;) {
    const uint64_t idx = h % cap_;
    const uint64_t contiguous = cap_ - idx;
    pad = contiguous < need ? contiguous : 0;  // a slot never wraps: skip to the start
    const uint64_t t = tail_.load(std::memory_order_acquire);
    if (h + pad + need - t > cap_) return false;
    if (head_.compare_exchange_weak(h, h + pad + need, std::memory_order_acq_rel, std::memory_order_relaxed)) break;
  }
  if (pad) {
    uint8_t* ph = base_ + h % cap_;
    const uint32_t pad_payload = static_cast<uint32_t>(pad - sizeof(Header));
    std::memcpy(ph, &pad_payload, 4);
    store_state(ph, kSkip);
  }
  const uint64_t pos = h + pad;
  uint8_t* hdr = base_ + pos % cap_;
  std::memcpy(hdr, &payload_bytes, 4);
  slot.data = hdr + sizeof(Header);
  slot.payload_bytes = payload_bytes;
  slot.pos = pos;
  return true;
}

void RecordRing::commit(const Slot& slot)
{
  store_state(base_ + slot.pos % cap_, kCommitted);
}

void RecordRing::cancel(const Slot& slot)
{
  store_state(base_ + slot.pos % cap_, kSkip);
}

const uint8_t* RecordRing::peek(uint32_t& payload_bytes)
{
  for (;;) {
    const uint64_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return nullptr;
    uint8_t* hdr = base_ + t % cap_;
    const uint32_t state = load_state(hdr);
    if (state == kEmpty) return nullptr;  // reserved, still being filled
    uint32_t payload;
    std::memcpy(&payload, hdr, 4);
    const uint32_t size = slot_size(payload);
    if (state == kSkip) {
      std::memset(hdr, 0, size);
      tail_.store(t + size, std::memory_order_release);
      continue;
    }
    peeked_size_ = size;
    payload_bytes = payload;
    return hdr + sizeof(Header);
  }
}

void RecordRing::pop()
{
  const uint64_t t = tail_.load(std::memory_order_relaxed);
  uint8_t* hdr = base_ + t % cap_;
  // Zero what was consumed: a later slot header may land anywhere in it and must read "empty"
  // until its producer commits.
  std::memset(hdr, 0, peeked_size_);
  tail_.store(t + peeked_size_, std::memory_order_release);
  peeked_size_ = 0;
}

}  // namespace naostack::logger
