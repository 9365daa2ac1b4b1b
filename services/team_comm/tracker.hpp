// What a robot knows of its teammates from their team messages (issue 18), plain C++ without
// DDS: every datagram that arrives on the team port is fed in; rejected ones are counted per
// reason, accepted ones update the sender's record (received, lost from sequence gaps with
// wrap-around, last receive time -> age, the last message).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "services/team_comm/message.hpp"

namespace naostack::team_comm {

// Drops per reason, indexed by UnpackError (none: accepted).
struct RxStats {
  std::array<uint64_t, kUnpackErrors> by_reason{};
  uint64_t own_echo = 0;  // our own broadcasts coming back (not a drop, not a teammate)
  uint64_t accepted = 0;
  uint64_t dropped() const
  {
    uint64_t n = 0;
    for (size_t i = 1; i < kUnpackErrors; ++i) n += by_reason[i];
    return n;
  }
  uint64_t count(UnpackError e) const { return by_reason[static_cast<size_t>(e)]; }
};

struct Teammate {
  bool known = false;       // at least one message accepted
  uint64_t received = 0;    // messages accepted
  uint64_t lost = 0;        // messages missing in the sequence
  uint64_t duplicates = 0;  // the same sequence number again
  uint64_t late = 0;        // older than the newest (reordered): counted, not taken as newest
  uint64_t restarts = 0;    // a new sequence counter: the sender restarted (or a new robot took the number)
  double last_rx_s = 0;     // receive time of the newest message
  TeamMessage last;         // the newest message
  // Losses among the messages expected (received + lost), 0..1.
  double loss_ratio() const
  {
    const double expected = static_cast<double>(received + lost);
    return expected > 0 ? static_cast<double>(lost) / expected : 0.0;
  }
};

class TeammateTracker {
public:
  // `own_team`, `own_player`: whose messages are ours (echoes of our own broadcast).
  // `reorder_window`: a sequence number at most this far behind the newest, with a sender clock
  // (time_ms) up to 10 s older, is a late message; any other step back, or a step forward larger
  // than the sender's clock allows at 10 messages per second, is a restart of the sender's counter.
  TeammateTracker(uint8_t own_team, uint8_t own_player, uint16_t reorder_window = 64);

  // The identity can change at run time (replacement robot): counts are kept.
  void set_identity(uint8_t own_team, uint8_t own_player);

  // Feeds one datagram received at `now_s` (monotonic seconds). Returns the unpack result
  // (error none for an own echo too: check `echo`).
  UnpackResult receive(const uint8_t* data, size_t len, double now_s, bool* echo = nullptr);

  const RxStats& stats() const { return stats_; }
  // Player numbers 1..kMaxPlayerNumber.
  const Teammate& teammate(uint8_t player) const { return mates_.at(player); }
  // Seconds since the newest message of `player`, or a negative number when none came.
  double age_s(uint8_t player, double now_s) const;
  // The player number last seen speaking another version, and that version (0: none).
  uint8_t other_version_player() const { return other_version_player_; }
  uint8_t other_version() const { return other_version_; }

private:
  uint8_t team_;
  uint8_t player_;
  uint16_t reorder_window_;
  RxStats stats_;
  std::array<Teammate, kMaxPlayerNumber + 1> mates_{};  // index 0 unused
  uint8_t other_version_player_ = 0;
  uint8_t other_version_ = 0;
};

}  // namespace naostack::team_comm
