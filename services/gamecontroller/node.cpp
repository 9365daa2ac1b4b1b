#include "services/gamecontroller/node.hpp"

namespace naostack::gamecontroller {

const naostack::runtime::ParamTable<NodeParams>& node_table()
{
  using naostack::runtime::in;
  static const auto t =
      naostack::runtime::ParamTable<NodeParams>()
          .number("version", &NodeParams::version, in(0, 255), "",
                  "RoboCupGameControlData version accepted: 18 (SPL 2024/2025) or 20 (2026); others rejected, counted")
          .text("listen_address", &NodeParams::listen_address, {},
                "address to receive on; 0.0.0.0: the broadcast on every interface", true)
          .number("port", &NodeParams::port, in(0, 65535), "",
                  "GameController data port (GAMECONTROLLER_DATA_PORT); 0: any (tests)")
          .number("return_port", &NodeParams::return_port, in(0, 65535), "",
                  "GameController port return packets go to (GAMECONTROLLER_RETURN_PORT)")
          .number("return_period_s", &NodeParams::return_period_s, in(0.5, 2.0), "s",
                  "return packet period (DESIGN §6: the GameController expects 0.5-2 Hz)")
          .flag("send_returns", &NodeParams::send_returns,
                "send return packets at all (off for tools that only listen)")
          .rule("version", [](const NodeParams& p) {
            return layout_for(static_cast<uint8_t>(p.version))
                       ? ""
                       : "GameControlData version " + std::to_string(p.version) + " is not supported (18 or 20)";
          });
  return t;
}

namespace {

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
    : Node(ctx), p_(declare(node_table())), version_(static_cast<uint8_t>(p_.version)),
      state_pub_(publish(topics::game_state))
{
  // Team and player number: the robot's identity. Packets in which neither team is ours are
  // rejected; until an identity with a team arrives every packet is (nothing to compare with).
  follow_identity([this] {
    team_ = static_cast<uint8_t>(identity().team_number);
    player_ = static_cast<uint8_t>(identity().player_number);
    state_.return_team_number(team_);
    state_.return_player_number(player_);
    diag(naostack::runtime::Severity::info, "identity",
         "team " + std::to_string(team_) + ", player " + std::to_string(player_) + " (" + identity().source + ")");
  });
  subscribe(topics::health, [this](const nao::RobotHealth& h) { fallen_ = (h.warnings() & nao::WARN_FALLEN) != 0; });
  every(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(p_.return_period_s)),
      [this] { send_return(); }, "RoboCupGameControlReturnData to the GameController");
  if (describing()) return;  // no socket, no receive thread
  socket_.bind(make_endpoint(p_.listen_address, static_cast<uint16_t>(p_.port), "listen_address"));
  diag(naostack::runtime::Severity::info, "listening",
       "listening on " + std::to_string(socket_.local_port()) + " for version " + std::to_string(p_.version) +
           "; team and player number from nao/identity");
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
      diag(naostack::runtime::Severity::error, "receive", "receive failed");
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
  ParseResult r = parse(data, std::min(size, kMaxDatagram), version_, team_);
  // Team 0 (no identity yet) makes parse() accept any game: a packet is not ours until we know
  // our team, so it is rejected as another team's once it passed every other check.
  if (team_ == 0 && r.ok()) {
    r.error = ParseError::team;
    r.message = "no team number yet (nao/identity has not arrived)";
  }
  const ParseError error = size > kMaxDatagram ? ParseError::size : r.error;
  uint64_t rejected = 0;  // of this reason, this one included
  switch (error) {
    case ParseError::none:
      break;
    case ParseError::size:
      state_.rejected_size(static_cast<uint32_t>(rejected = state_.rejected_size() + 1ull));
      break;
    case ParseError::header:
      state_.rejected_header(static_cast<uint32_t>(rejected = state_.rejected_header() + 1ull));
      break;
    case ParseError::version:
      state_.rejected_version(static_cast<uint32_t>(rejected = state_.rejected_version() + 1ull));
      break;
    case ParseError::team:
      state_.rejected_team(static_cast<uint32_t>(rejected = state_.rejected_team() + 1ull));
      break;
  }
  if (error != ParseError::none) {
    // Named, with the sender; one line a second per reason: a flood of wrong packets must not
    // flood the log.
    diag(naostack::runtime::Severity::warning, to_string(error), [&] {
      return "rejected packet #" + std::to_string(rejected) + " (" + to_string(error) + ") from " + from.str() + ": " +
             (size > kMaxDatagram ? std::to_string(size) + " bytes, too long" : r.message);
    });
    return;
  }
  penalties_.update(r.data);
  copy_to_idl(r.data, penalties_, state_);
  state_.packets_accepted(state_.packets_accepted() + 1);
  // Returns go back to the GameController that sent this, on its return port (DESIGN §6).
  gc_ = from;
  gc_.port = static_cast<uint16_t>(p_.return_port);
  have_gc_ = true;
  state_.header().stamp_ns(0);  // stamped now by publish()
  state_pub_.publish(state_);
}

void GameControllerNode::send_return()
{
  // No return without a number: a substitute (player 0) must not speak for a player.
  if (!p_.send_returns || !have_gc_ || team_ == 0 || player_ == 0) return;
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
