#include "tools/gc_sim/game.hpp"

#include <algorithm>
#include <sstream>

#include "services/team_comm/budget.hpp"
#include "services/team_comm/message.hpp"

namespace naostack::gc_sim {

namespace gc = naostack::gamecontroller;

std::string Report::json() const
{
  std::ostringstream o;
  o << "{\"finished\": " << (finished ? "true" : "false") << ", \"messages\": " << messages
    << ", \"counted\": " << counted << ", \"budget_left\": " << budget_left << ", \"over_budget\": " << over_budget
    << ", \"oversized\": " << oversized << ", \"malformed\": " << malformed << ", \"max_size\": " << max_size
    << ", \"players\": {";
  bool first = true;
  for (const auto& [p, r] : players) {
    o << (first ? "" : ", ") << "\"" << p << "\": {\"messages\": " << r.messages
      << ", \"while_penalized\": " << r.while_penalized << ", \"returns\": " << r.returns
      << ", \"penalties\": " << r.penalties << "}";
    first = false;
  }
  o << "}}";
  return o.str();
}

Game::Game(const GameOptions& o) : o_(o), rng_(o.seed), budget_(o.budget)
{
  clock_s_ = o_.half_s;
  for (int p = 1; p <= o_.players; ++p) report_.players[p];
}

void Game::kickoff()
{
  state_ = gc::kStateReady;
  phase_left_s_ = o_.ready_s;
}

void Game::start_half()
{
  kickoff();
  std::uniform_real_distribution<double> at(0, o_.half_s);
  goals_.clear();
  for (int g = 0; g < o_.goals_per_half; ++g) goals_.push_back(at(rng_));
  std::sort(goals_.begin(), goals_.end());
}

void Game::advance(double dt, double real_s)
{
  if (report_.finished) return;
  // Penalties run out on the game clock, in every state but INITIAL.
  if (state_ != gc::kStateInitial) {
    for (auto& p : pen_) p.left_s = std::max(0.0, p.left_s - dt);
  }
  switch (state_) {
    case gc::kStateInitial:
      if ((initial_left_s_ -= dt) <= 0) start_half();
      break;
    case gc::kStateReady:
      if ((phase_left_s_ -= dt) <= 0) {
        state_ = gc::kStateSet;
        phase_left_s_ = o_.set_s;
      }
      break;
    case gc::kStateSet:
      if ((phase_left_s_ -= dt) <= 0) state_ = gc::kStatePlaying;
      break;
    case gc::kStatePlaying: {
      clock_s_ -= dt;
      // Penalties: a Poisson process over the own players not penalized.
      std::uniform_real_distribution<double> u(0, 1);
      if (u(rng_) < o_.penalties_per_min * dt / 60.0) {
        std::uniform_int_distribution<int> who(1, o_.players);
        const int p = who(rng_);
        if (pen_[p - 1].left_s <= 0) {
          pen_[p - 1] = {o_.penalty_s, real_s};
          ++report_.players[p].penalties;
        }
      }
      if (!goals_.empty() && clock_s_ <= goals_.back()) {
        goals_.pop_back();
        kickoff();
      } else if (clock_s_ <= 0) {
        if (first_half_) {
          first_half_ = false;
          clock_s_ = o_.half_s;
          state_ = gc::kStateFinished;
          phase_left_s_ = o_.half_time_s;
          for (auto& p : pen_) p.left_s = 0;
        } else {
          state_ = gc::kStateFinished;
          report_.finished = true;
        }
      }
      break;
    }
    case gc::kStateFinished:
      // Half time (the game's end returned above): the second half starts.
      if ((phase_left_s_ -= dt) <= 0) start_half();
      break;
    default:
      break;
  }
  report_.budget_left = budget_;
}

gc::ControlData Game::packet()
{
  gc::ControlData d;
  d.version = o_.version;
  d.packet_number = packet_number_++;
  d.players_per_team = static_cast<uint8_t>(o_.players);
  d.competition_type = 0;
  d.game_phase = team_comm::kGamePhaseNormal;
  d.state = state_;
  d.first_half = first_half_ ? 1 : 0;
  d.secs_remaining = static_cast<int16_t>(std::max(0.0, clock_s_));
  d.secondary_time = static_cast<int16_t>(state_ == gc::kStateReady || state_ == gc::kStateSet ? phase_left_s_ : 0);
  for (int t = 0; t < 2; ++t) {
    auto& ti = d.teams[t];
    ti.team_number = static_cast<uint8_t>(t == 0 ? o_.team : o_.opponent);
    ti.message_budget = static_cast<uint16_t>(t == 0 ? std::max(0, budget_) : o_.budget);
    ti.goalkeeper = 1;
    for (int p = 0; p < gc::kMaxPlayers; ++p) {
      auto& r = ti.players[p];
      if (p >= o_.players) {
        r.penalty = o_.version == 20 ? gc::kPenaltySubstituteV20 : gc::kPenaltySubstituteV18;
      } else if (t == 0 && pen_[p].left_s > 0) {
        r.penalty = 5;  // PENALTY_SPL_PLAYER_PUSHING
        r.secs_till_unpenalised = static_cast<uint8_t>(std::min(255.0, pen_[p].left_s));
      }
    }
  }
  return d;
}

void Game::team_message(const uint8_t* data, size_t len, double real_s)
{
  ++report_.messages;
  report_.max_size = std::max(report_.max_size, len);
  if (len > team_comm::kMaxPayload) ++report_.oversized;
  const bool counted = team_comm::counted_state(state_) && !report_.finished;
  if (counted) {
    ++report_.counted;
    if (budget_ <= 0)
      ++report_.over_budget;
    else
      --budget_;
    report_.budget_left = budget_;
  }
  const auto r = team_comm::unpack(data, len, static_cast<uint8_t>(o_.team));
  if (!r.ok()) {
    ++report_.malformed;
    return;
  }
  const int p = r.message.player;
  auto& pr = report_.players[p];
  ++pr.messages;
  if (p >= 1 && p <= gc::kMaxPlayers && pen_[p - 1].left_s > 0 &&
      real_s - pen_[p - 1].since_real_s > o_.penalty_grace_real_s)
    ++pr.while_penalized;
}

void Game::return_packet(const uint8_t* data, size_t len)
{
  const auto r = gc::parse_return(data, len);
  if (!r || r->team_number != o_.team) return;
  ++report_.players[r->player_number].returns;
}

}  // namespace naostack::gc_sim
