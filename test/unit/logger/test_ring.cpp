// The logger's ring: no blocking, exact drop accounting, records come out intact and in order.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <map>
#include <thread>
#include <vector>

#include "services/logger/ring_buffer.hpp"

using naostack::logger::RecordRing;

TEST(RecordRing, RecordsComeOutInOrderAcrossManyWraps)
{
  RecordRing ring(1000);
  uint32_t next_in = 0, next_out = 0;
  for (int round = 0; round < 2000; ++round) {
    const uint32_t n = 1 + (round * 37) % 150;
    RecordRing::Slot s;
    if (ring.reserve(n, s)) {
      std::memset(s.data, static_cast<int>(next_in & 0xff), n);
      std::memcpy(s.data, &next_in, n >= 4 ? 4 : 0);
      ring.commit(s);
      next_in++;
    }
    if (round % 3 != 0) {
      uint32_t got = 0;
      if (const uint8_t* p = ring.peek(got)) {
        if (got >= 4) {
          uint32_t id;
          std::memcpy(&id, p, 4);
          EXPECT_EQ(id, next_out);
        }
        EXPECT_EQ(p[got - 1], static_cast<uint8_t>(got >= 4 && got == 4 ? (next_out >> 24) : next_out & 0xff));
        ring.pop();
        next_out++;
      }
    }
  }
  uint32_t got;
  while (ring.peek(got)) {
    ring.pop();
    next_out++;
  }
  EXPECT_EQ(next_in, next_out);
  EXPECT_GT(next_in, 1000u);
  EXPECT_EQ(ring.used(), 0u);
}

TEST(RecordRing, FullRingRefusesAtOnceAndRecoversAfterConsuming)
{
  RecordRing ring(256);
  RecordRing::Slot s;
  int accepted = 0;
  while (ring.reserve(40, s)) {
    ring.commit(s);
    accepted++;
  }
  EXPECT_EQ(accepted, 256 / 48);
  EXPECT_FALSE(ring.reserve(40, s));
  uint32_t n;
  ASSERT_NE(ring.peek(n), nullptr);
  EXPECT_EQ(n, 40u);
  ring.pop();
  EXPECT_TRUE(ring.reserve(40, s));
  ring.commit(s);
  EXPECT_FALSE(ring.reserve(ring.max_payload() + 1, s));
}

TEST(RecordRing, UncommittedSlotHoldsBackLaterOnesAndCancelledSlotsAreSkipped)
{
  RecordRing ring(4096);
  RecordRing::Slot a, b, c;
  ASSERT_TRUE(ring.reserve(10, a));
  ASSERT_TRUE(ring.reserve(10, b));
  ASSERT_TRUE(ring.reserve(10, c));
  a.data[0] = 'a';
  c.data[0] = 'c';
  ring.commit(c);
  uint32_t n;
  EXPECT_EQ(ring.peek(n), nullptr);  // a still being filled
  ring.commit(a);
  ring.cancel(b);
  const uint8_t* p = ring.peek(n);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p[0], 'a');
  ring.pop();
  p = ring.peek(n);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p[0], 'c');
  ring.pop();
  EXPECT_EQ(ring.peek(n), nullptr);
}

TEST(RecordRing, ManyProducersOneConsumerLoseNothingThatWasAcceptedAndCountDropsExactly)
{
  RecordRing ring(64 * 1024);
  constexpr int kProducers = 4, kPer = 50000;
  std::atomic<uint64_t> accepted[kProducers] = {}, dropped[kProducers] = {};
  std::atomic<bool> done{false};
  std::map<int, uint32_t> last;
  uint64_t consumed[kProducers] = {};
  std::thread consumer([&] {
    uint32_t n;
    for (;;) {
      const uint8_t* p = ring.peek(n);
      if (!p) {
        if (done.load() && !ring.peek(n)) break;
        std::this_thread::yield();
        continue;
      }
      uint32_t who, seq;
      std::memcpy(&who, p, 4);
      std::memcpy(&seq, p + 4, 4);
      ASSERT_LT(who, static_cast<uint32_t>(kProducers));
      ASSERT_EQ(n, 8 + (seq % 200));
      for (uint32_t i = 8; i < n; ++i) ASSERT_EQ(p[i], static_cast<uint8_t>(seq + i)) << "record torn";
      if (last.count(static_cast<int>(who))) {
        ASSERT_GT(seq, last[static_cast<int>(who)]) << "order within a producer";
      }
      last[static_cast<int>(who)] = seq;
      consumed[who]++;
      ring.pop();
    }
  });
  std::vector<std::thread> producers;
  for (int w = 0; w < kProducers; ++w) {
    producers.emplace_back([&, w] {
      for (uint32_t seq = 0; seq < kPer; ++seq) {
        const uint32_t n = 8 + seq % 200;
        RecordRing::Slot s;
        if (!ring.reserve(n, s)) {
          dropped[w]++;
          continue;
        }
        const uint32_t who = static_cast<uint32_t>(w);
        std::memcpy(s.data, &who, 4);
        std::memcpy(s.data + 4, &seq, 4);
        for (uint32_t i = 8; i < n; ++i) s.data[i] = static_cast<uint8_t>(seq + i);
        ring.commit(s);
        accepted[w]++;
      }
    });
  }
  for (auto& t : producers) t.join();
  done.store(true);
  consumer.join();
  for (int w = 0; w < kProducers; ++w) {
    EXPECT_EQ(accepted[w] + dropped[w], static_cast<uint64_t>(kPer));
    EXPECT_EQ(consumed[w], accepted[w].load()) << "producer " << w;
  }
}
