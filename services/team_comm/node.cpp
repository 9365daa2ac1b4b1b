#include "services/team_comm/node.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>

#include "services/gamecontroller/gc_protocol.hpp"

namespace naostack::team_comm {

namespace gc = naostack::gamecontroller;

const runtime::ParamTable<NodeParams>& node_table()
{
  using runtime::in;
  static const auto t =
      runtime::ParamTable<NodeParams>()
          .nested("", &NodeParams::lib, params_table())
          .number("port", &NodeParams::port, in(0, 65535), "", "team port; 0: 10000 + team number (SPL rules)")
          .text("listen_address", &NodeParams::listen_address, {},
                "address to receive on; 0.0.0.0: the broadcast on every interface", true)
          .text("broadcast_address", &NodeParams::broadcast_address, {},
                "where messages go: the field network's broadcast address (255.255.255.255: the default route's)", true)
          .number("tick_s", &NodeParams::tick_s, in(0.01, 1.0), "s", "how often the budget planner is asked")
          .number("status_period_s", &NodeParams::status_period_s, in(0.1, 10.0), "s", "nao/team_messages period")
          .number("clock_speedup", &NodeParams::clock_speedup, in(1.0, 100.0), "",
                  "game clock speed-up of a GameController simulator (tests only; 1 on a robot)")
          .number("news.battery", &NodeParams::news_battery, in(0.0, 1.0), "", "a battery change this large is news")
          .number("news.temperature_c", &NodeParams::news_temperature_c, in(0.0, 100.0), "C",
                  "a hottest-joint temperature change this large is news")
          .number("news.obstacle_m", &NodeParams::news_obstacle_m, in(0.0, 10.0), "m",
                  "the nearest obstacle moving this far (or one more or fewer) is news");
  return t;
}

TeamCommNode::TeamCommNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(node_table())), planner_(p_.lib.budget),
      tracker_(0, 0, static_cast<uint16_t>(p_.lib.reorder_window)), pub_(publish(topics::team_messages))
{
  broadcast_ = gc::make_endpoint(p_.broadcast_address, 0, "team_comm broadcast_address");
  const char* gm = std::getenv("NAOSTACK_GAME_MODE");
  game_mode_ = gm && std::string(gm) == "1";
  mine_.battery = std::numeric_limits<float>::quiet_NaN();
  mine_.hottest_joint_c = std::numeric_limits<float>::quiet_NaN();
  msg_.teammates().reserve(kMaxPlayerNumber);
  follow_identity([this] {
    const auto& id = identity();
    mine_.team = static_cast<uint8_t>(id.team_number);
    mine_.player = static_cast<uint8_t>(id.player_number);
    mine_.goalkeeper = id.goalkeeper;
    tracker_.set_identity(mine_.team, mine_.player);
    identity_news_ = true;
    team_ = id.team_number;
    want_port_ = p_.port != 0 ? p_.port : (team_ > 0 ? kTeamPortBase + team_ : 0);
  });
  subscribe(topics::game_state, [this](const nao::GameState& g) { on_game_state(g); });
  subscribe(topics::health, [this](const nao::RobotHealth& h) { on_health(h); });
  subscribe(topics::obstacle_model, [this](const nao::ObstacleModel& m) { on_obstacles(m); });
  every(
      std::chrono::nanoseconds(static_cast<int64_t>(p_.tick_s * 1e9)), [this] { tick(); },
      "a team message when the budget planner allows one");
  every(
      std::chrono::nanoseconds(static_cast<int64_t>(p_.status_period_s * 1e9)), [this] { publish_status(); },
      "nao/team_messages: teammates, sends, drops");
  if (describing()) return;  // no socket, no receive thread
  thread_ = std::thread([this] { receive_loop(); });
}

TeamCommNode::~TeamCommNode()
{
  shutdown();
}

void TeamCommNode::on_shutdown()
{
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

double TeamCommNode::now_s() const
{
  return static_cast<double>(runtime::now_ns()) * 1e-9 * p_.clock_speedup;
}

void TeamCommNode::receive_loop()
{
  std::unique_ptr<gc::UdpSocket> rx;
  std::array<uint8_t, 512> buf{};
  while (!stop_) {
    const int want = want_port_.load();
    if (want != bound_port_.load()) {
      rx.reset();
      bound_port_ = 0;
      if (want != 0) {
        try {
          rx = std::make_unique<gc::UdpSocket>();
          rx->bind(gc::make_endpoint(p_.listen_address, static_cast<uint16_t>(want), "listen_address"));
          bound_port_ = want;
          diag(runtime::Severity::info, "listening", "team messages on port " + std::to_string(want));
        } catch (const std::exception& e) {
          rx.reset();
          diag(runtime::Severity::error, "bind", e.what());
        }
      }
    }
    if (!rx) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    gc::Endpoint from;
    const long n = rx->receive(buf.data(), buf.size(), from, 100);
    if (n == 0) continue;
    if (n == -1) {
      diag(runtime::Severity::error, "receive", "receive failed");
      continue;
    }
    // n is the datagram's real size (MSG_TRUNC): an oversized one is rejected by its length.
    const size_t len = n < 0 ? 0 : static_cast<size_t>(n);
    std::lock_guard lock(mutex());
    const UnpackResult r = tracker_.receive(buf.data(), len, now_s());
    if (!r.ok()) {
      diag(runtime::Severity::warning, to_string(r.error),
           [&] { return "dropped a team message from " + from.str() + " (" + to_string(r.error) + "): " + r.what; });
    }
  }
}

void TeamCommNode::on_game_state(const nao::GameState& g)
{
  int t = -1;
  for (int i = 0; i < 2; ++i) {
    if (team_ != 0 && g.teams()[i].team_number() == team_) t = i;
  }
  if (t < 0) return;
  const auto& team = g.teams()[t];
  GameInput in;
  in.budget = team.message_budget();
  in.state = g.state();
  in.game_phase = g.game_phase();
  in.first_half = g.first_half() != 0;
  in.secs_remaining = g.secs_remaining();
  in.secondary_time = g.secondary_time();
  // Competition phase 1 (version 18: play-off) may go to a shoot-out; version 20 does not say.
  in.playoff = g.competition_phase() == 1;
  int active = 0;
  const int players = std::min<int>(g.players_per_team() ? g.players_per_team() : gc::kMaxPlayers, gc::kMaxPlayers);
  for (int i = 0; i < players; ++i) {
    if (team.players()[i].penalty() == gc::kPenaltyNone) ++active;
  }
  const int me = identity().player_number;
  penalized_ = me < 1 || me > gc::kMaxPlayers || team.players()[me - 1].penalty() != gc::kPenaltyNone;
  in.active_players = std::max(1, active);
  in.own_penalized = penalized_;
  planner_.update(in, now_s());
  has_game_ = true;
  budget_ = in.budget;
}

void TeamCommNode::on_health(const nao::RobotHealth& h)
{
  mine_.fallen = (h.warnings() & nao::WARN_FALLEN) != 0;
  mine_.battery = h.battery_charge();
  float hottest = std::numeric_limits<float>::quiet_NaN();
  for (float t : h.joint_temperature_c()) {
    if (std::isfinite(t) && !(t <= hottest)) hottest = t;
  }
  mine_.hottest_joint_c = hottest;
  mine_.trouble = static_cast<uint16_t>(h.warnings() & 0xffffu);
  mine_.build_id = build_id_of(h.software_version().to_string());
}

void TeamCommNode::on_obstacles(const nao::ObstacleModel& m)
{
  std::array<TeamObstacle, 32> all{};
  size_t n = 0;
  for (const auto& o : m.obstacles()) {
    if (n == all.size()) break;
    all[n++] = {static_cast<float>(o.position_m().x() * 1000.0), static_cast<float>(o.position_m().y() * 1000.0),
                static_cast<uint8_t>(o.sources() & kObstacleSourceMask)};
  }
  set_nearest_obstacles(mine_, std::span<const TeamObstacle>(all.data(), n));
}

bool TeamCommNode::news() const
{
  if (!sent_once_ || identity_news_) return true;
  const TeamMessage& a = mine_;
  const TeamMessage& b = last_sent_;
  if (a.fallen != b.fallen || a.goalkeeper != b.goalkeeper || a.trouble != b.trouble || a.build_id != b.build_id)
    return true;
  auto moved = [](float x, float y, double by) { return !(std::fabs(x - y) < by); };
  if (std::isfinite(a.battery) != std::isfinite(b.battery) ||
      (std::isfinite(a.battery) && moved(a.battery, b.battery, p_.news_battery)))
    return true;
  if (std::isfinite(a.hottest_joint_c) != std::isfinite(b.hottest_joint_c) ||
      (std::isfinite(a.hottest_joint_c) && moved(a.hottest_joint_c, b.hottest_joint_c, p_.news_temperature_c)))
    return true;
  if (a.obstacle_count != b.obstacle_count) return true;
  for (size_t i = 0; i < a.obstacle_count; ++i) {
    const double d = std::hypot(a.obstacles[i].x_mm - b.obstacles[i].x_mm, a.obstacles[i].y_mm - b.obstacles[i].y_mm);
    if (!(d < p_.news_obstacle_m * 1000.0)) return true;
  }
  return false;
}

void TeamCommNode::tick()
{
  if (mine_.team == 0 || mine_.player == 0) return;  // no number: nobody to speak for
  const double now = now_s();
  if (penalized_) {
    // A penalized robot sends nothing and leaves its share to the others.
    if (planner_.may_send(now, news())) ++held_penalized_;
    return;
  }
  const bool has_news = news();
  if (!planner_.may_send(now, has_news)) return;
  TeamMessage m = mine_;
  m.sequence = static_cast<uint16_t>(sent_ + send_failed_);
  m.time_ms = static_cast<uint32_t>(static_cast<uint64_t>(now * 1000.0));
  std::array<uint8_t, kMaxPayload> bytes{};
  const size_t n = pack(m, bytes.data(), bytes.size());
  if (n == 0) return;
  gc::Endpoint to = broadcast_;
  to.port = static_cast<uint16_t>(p_.port != 0 ? p_.port : kTeamPortBase + mine_.team);
  const bool ok = tx_.send_to(to, bytes.data(), n);
  planner_.sent(now);  // a failed send may still have gone out: it counts against the budget
  if (!ok) {
    ++send_failed_;
    diag(runtime::Severity::warning, "send", "team message not sent to " + p_.broadcast_address);
    return;
  }
  ++sent_;
  last_sent_ = m;
  sent_once_ = true;
  identity_news_ = false;
}

void TeamCommNode::publish_status()
{
  const double now = now_s();
  msg_.team_number(mine_.team);
  msg_.player_number(mine_.player);
  msg_.game_mode(game_mode_);
  msg_.teammates().clear();
  for (int p = 1; p <= kMaxPlayerNumber; ++p) {
    const Teammate& t = tracker_.teammate(static_cast<uint8_t>(p));
    if (!t.known) continue;
    const TeamMessage& m = t.last;
    nao::Teammate o;
    o.player_number(m.player);
    o.goalkeeper(m.goalkeeper);
    o.fallen(m.fallen);
    o.pose_known(m.pose_known);
    o.pose_x_m(m.pose_x_mm * 1e-3f);
    o.pose_y_m(m.pose_y_mm * 1e-3f);
    o.pose_theta_rad(m.pose_theta_rad);
    o.pose_quality(m.pose_quality);
    o.ball_seen(m.ball_seen);
    o.ball_x_m(m.ball_x_mm * 1e-3f);
    o.ball_y_m(m.ball_y_mm * 1e-3f);
    o.ball_age_s(m.ball_age_s);
    for (size_t i = 0; i < m.obstacle_count && i < 8; ++i) {
      nao::TeamObstacle ob;
      ob.x_m(m.obstacles[i].x_mm * 1e-3f);
      ob.y_m(m.obstacles[i].y_mm * 1e-3f);
      ob.type(m.obstacles[i].sources);
      o.obstacles().push_back(ob);
    }
    o.battery_charge(m.battery);
    o.hottest_joint_c(m.hottest_joint_c);
    o.trouble(m.trouble);
    o.build_id(m.build_id);
    o.version(kVersion);
    o.last_seq(m.sequence);
    o.age_s(static_cast<float>(tracker_.age_s(static_cast<uint8_t>(p), now) / p_.clock_speedup));
    o.received(static_cast<uint32_t>(t.received));
    o.lost(static_cast<uint32_t>(t.lost));
    msg_.teammates().push_back(o);
  }
  msg_.sent(sent_);
  msg_.send_failed(send_failed_);
  msg_.held_penalized(held_penalized_);
  msg_.budget_remaining(has_game_ ? budget_ : 0xffff);
  const double interval = planner_.plan().interval_s;
  msg_.send_interval_s(static_cast<float>(std::isfinite(interval) ? interval / p_.clock_speedup : -1.0));
  const RxStats& s = tracker_.stats();
  msg_.rejected_short(static_cast<uint32_t>(s.count(UnpackError::short_packet)));
  msg_.rejected_oversized(static_cast<uint32_t>(s.count(UnpackError::oversized)));
  msg_.rejected_header(static_cast<uint32_t>(s.count(UnpackError::header)));
  msg_.rejected_version(static_cast<uint32_t>(s.count(UnpackError::version)));
  msg_.rejected_foreign_team(static_cast<uint32_t>(s.count(UnpackError::foreign_team)));
  msg_.rejected_malformed(static_cast<uint32_t>(s.count(UnpackError::malformed)));
  msg_.own_echoes(static_cast<uint32_t>(s.own_echo));
  msg_.header().stamp_ns(0);
  pub_.publish(msg_);
}

}  // namespace naostack::team_comm
