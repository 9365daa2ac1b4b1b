#include "services/gamecontroller/node.hpp"

#include <iostream>

namespace naostack::gamecontroller {

namespace {

uint8_t byte_param(const naostack::runtime::Params& p, const std::string& key, int lo, int hi)
{
  const int v = p.get<int>(key);
  if (v < lo || v > hi) {
    throw naostack::runtime::ParamError(p.origin(), key,
                                        "must be " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                                            std::to_string(v));
  }
  return static_cast<uint8_t>(v);
}

void copy_to_idl(const ControlData& d, const PenaltyCounter& pc, nao::GameState& s)
{
  s.version(d.version);
  s.packet_number(d.packet_number);
  s.players_per_team(d.players_per_team);
  s.competition_phase(d.competition_phase);
  s.competition_type(d.competition_type);
  s.stopped(d.stopped);
  s.game_phase(d.game_phase);
  s.state(d.state);
  s.set_play(d.set_play);
  s.first_half(d.first_half);
  s.kicking_team(d.kicking_team);
  s.secs_remaining(d.secs_remaining);
  s.secondary_time(d.secondary_time);
  for (int t = 0; t < 2; ++t) {
    const TeamInfo& in = d.teams[t];
    nao::TeamInfo& out = s.teams()[t];
    out.team_number(in.team_number);
    out.field_player_colour(in.field_player_colour);
    out.goalkeeper_colour(in.goalkeeper_colour);
    out.goalkeeper(in.goalkeeper);
    out.score(in.score);
    out.penalty_shot(in.penalty_shot);
    out.single_shots(in.single_shots);
    out.message_budget(in.message_budget);
    for (int i = 0; i < kMaxPlayers; ++i) {
      nao::RobotInfo& r = out.players()[i];
      r.penalty(in.players[i].penalty);
      r.secs_till_unpenalised(in.players[i].secs_till_unpenalised);
      r.cautions(in.players[i].cautions);
      r.penalty_count(pc.count(t, i));
    }
  }
}

}  // namespace

GameControllerNode::GameControllerNode(naostack::runtime::NodeContext& ctx)
    : Node(ctx), version_(byte_param(params(), "version", 0, 255)), team_(byte_param(params(), "team_number", 1, 255)),
      player_(byte_param(params(), "player_number", 1, kMaxPlayers)),
      return_port_(static_cast<uint16_t>(param<int>("return_port"))), send_returns_(param<bool>("send_returns")),
      state_pub_(publish<nao::GameState>(topics::game_state))
{
  if (!layout_for(version_)) {
    throw naostack::runtime::ParamError(params().origin(), "version",
                                        "GameControlData version " + std::to_string(version_) +
                                            " is not supported (18 or 20)");
  }
  const int port = param<int>("port");
  if (port < 0 || port > 65535) throw naostack::runtime::ParamError(params().origin(), "port", "must be 0..65535");
  const double period = param<double>("return_period_s");
  // DESIGN §6: return packets at 0.5-2 Hz.
  if (period < 0.5 || period > 2.0) {
    throw naostack::runtime::ParamError(params().origin(), "return_period_s", "must be 0.5..2.0 s");
  }
  socket_.bind(make_endpoint(param<std::string>("listen_address"), static_cast<uint16_t>(port), "listen_address"));

  subscribe<nao::RobotHealth>(topics::health,
                              [this](const nao::RobotHealth& h) { fallen_ = (h.warnings() & nao::WARN_FALLEN) != 0; });
  every(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(period)),
        [this] { send_return(); });
  std::cerr << "gamecontroller: listening on " << socket_.local_port() << " for version " << int(version_) << ", team "
            << int(team_) << ", player " << int(player_) << "\n";
  thread_ = std::thread([this] { receive_loop(); });
}

GameControllerNode::~GameControllerNode()
{
  shutdown();
}

void GameControllerNode::on_shutdown()
{
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void GameControllerNode::receive_loop()
{
  std::array<uint8_t, kMaxDatagram> buf{};
  while (!stop_) {
    Endpoint from;
    const long n = socket_.receive(buf.data(), buf.size(), from, 100);
    if (n == 0) continue;
    if (n == -1) {
      std::cerr << "gamecontroller: receive failed\n";
      continue;
    }
    std::lock_guard lock(mutex());
    handle(buf.data(), n, from);
  }
}

void GameControllerNode::handle(const uint8_t* data, long len, const Endpoint& from)
{
  // len is the datagram's real size (MSG_TRUNC): an oversized one was cut to the buffer and is
  // rejected by size; -2 is an empty datagram.
  const size_t size = len < 0 ? 0 : static_cast<size_t>(len);
  const ParseResult r = parse(data, std::min(size, kMaxDatagram), version_, team_);
  const ParseError error = size > kMaxDatagram ? ParseError::size : r.error;
  if (error != ParseError::none) {
    // Named, with the sender, but rate-limited (1, 2, 4, 8, ... per reason): a flood of wrong
    // packets must not flood the log.
    const uint64_t n = ++reject_log_[static_cast<int>(error)];
    if ((n & (n - 1)) == 0) {
      std::cerr << "gamecontroller: rejected packet #" << n << " (" << to_string(error) << ") from " << from.str()
                << ": " << (size > kMaxDatagram ? std::to_string(size) + " bytes, too long" : r.message) << "\n";
    }
  }
  switch (error) {
    case ParseError::none:
      break;
    case ParseError::size:
      state_.rejected_size(state_.rejected_size() + 1);
      return;
    case ParseError::header:
      state_.rejected_header(state_.rejected_header() + 1);
      return;
    case ParseError::version:
      state_.rejected_version(state_.rejected_version() + 1);
      return;
    case ParseError::team:
      state_.rejected_team(state_.rejected_team() + 1);
      return;
  }
  penalties_.update(r.data);
  copy_to_idl(r.data, penalties_, state_);
  state_.packets_accepted(state_.packets_accepted() + 1);
  // Returns go back to the GameController that sent this, on its return port (DESIGN §6).
  gc_ = from;
  gc_.port = return_port_;
  have_gc_ = true;
  state_.header().stamp_ns(0);  // stamped now by publish()
  state_pub_.publish(state_);
}

void GameControllerNode::send_return()
{
  if (!send_returns_ || !have_gc_) return;
  ReturnData r;
  r.player_number = player_;
  r.team_number = team_;
  r.fallen = fallen_ ? 1 : 0;
  const auto bytes = encode_return(r);
  if (return_socket_.send_to(gc_, bytes.data(), bytes.size())) {
    state_.returns_sent(state_.returns_sent() + 1);
  }
}

}  // namespace naostack::gamecontroller
