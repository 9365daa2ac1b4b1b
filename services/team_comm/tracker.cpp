#include "services/team_comm/tracker.hpp"

namespace naostack::team_comm {

namespace {

// A message whose sender's clock is at most this much older than the newest is late (reordered
// in the network); older: the sender rebooted.
constexpr int32_t kLateMs = 10000;
// No sender sends more than one message per this (the planner's min_period_s is 500 ms): a
// forward gap larger than the time since the newest allows is a restarted counter, not losses.
constexpr int32_t kMinSendPeriodMs = 100;

}  // namespace

TeammateTracker::TeammateTracker(uint8_t own_team, uint8_t own_player, uint16_t reorder_window)
    : team_(own_team), player_(own_player), reorder_window_(reorder_window)
{}

void TeammateTracker::set_identity(uint8_t own_team, uint8_t own_player)
{
  team_ = own_team;
  player_ = own_player;
}

UnpackResult TeammateTracker::receive(const uint8_t* data, size_t len, double now_s, bool* echo)
{
  if (echo) *echo = false;
  UnpackResult r = unpack(data, len, team_);
  if (!r.ok()) {
    ++stats_.by_reason[static_cast<size_t>(r.error)];
    if (r.error == UnpackError::version) {
      other_version_player_ = r.player;
      other_version_ = r.version;
    }
    return r;
  }
  const TeamMessage& m = r.message;
  if (m.player == player_) {
    ++stats_.own_echo;
    if (echo) *echo = true;
    return r;
  }
  ++stats_.accepted;
  Teammate& t = mates_[m.player];
  if (!t.known) {
    t.known = true;
  } else {
    // Sequence numbers modulo 2^16, the sender's clock (ms) as a signed difference: it tells a
    // late message (older clock) from a restarted counter (the node restarted: clock newer, or the
    // robot rebooted: clock far older), and a real gap from one no sender could have made.
    const uint16_t ahead = static_cast<uint16_t>(m.sequence - t.last.sequence);
    const uint16_t behind = static_cast<uint16_t>(t.last.sequence - m.sequence);
    const int32_t dt_ms = static_cast<int32_t>(m.time_ms - t.last.time_ms);
    if (ahead == 0 && dt_ms == 0) {
      ++t.duplicates;
      return r;
    }
    if (ahead != 0 && behind <= reorder_window_ && dt_ms < 0 && dt_ms >= -kLateMs) {
      // A late message: it was counted as lost when the newer one came; it arrived after all.
      ++t.late;
      ++t.received;
      if (t.lost > 0) --t.lost;
      return r;
    }
    if (ahead != 0 && ahead < 0x8000 && dt_ms >= 0 && ahead - 1 <= dt_ms / kMinSendPeriodMs) {
      t.lost += ahead - 1u;
    } else {
      ++t.restarts;  // a new counter: nothing lost that can be known
    }
  }
  ++t.received;
  t.last = m;
  t.last_rx_s = now_s;
  return r;
}

double TeammateTracker::age_s(uint8_t player, double now_s) const
{
  if (player < 1 || player > kMaxPlayerNumber || !mates_[player].known) return -1.0;
  return now_s - mates_[player].last_rx_s;
}

}  // namespace naostack::team_comm
