// team_comm node (issue 18): the robot's SPL team messages. Sends what teammates need (player,
// fallen, the obstacle model's nearest obstacles, a health digest; pose and ball once naostack has
// them) as one message of at most 128 bytes (message.hpp) by UDP broadcast to port 10000 + team,
// when the budget planner (budget.hpp) allows it: inside the team's remaining GameController
// budget until the end of the game, nothing while penalized or without a player number. Hears
// the teammates' messages on the same port (tracker.hpp) and publishes them with age and loss per
// teammate, and every drop by reason, on nao/team_messages.
#pragma once

#include <array>
#include <atomic>
#include <thread>

#include "services/gamecontroller/udp_socket.hpp"
#include "services/runtime/node.hpp"
#include "services/team_comm/budget.hpp"
#include "services/team_comm/message.hpp"
#include "services/team_comm/params.hpp"
#include "services/team_comm/tracker.hpp"

namespace naostack::team_comm {

struct NodeParams {
  Params lib;
  int port;                       // 0: 10000 + team number (SPL rules)
  std::string listen_address;     // address to receive on
  std::string broadcast_address;  // where messages go
  double tick_s;                  // how often the planner is asked
  double status_period_s;         // nao/team_messages period
  double clock_speedup;           // game clock speed-up of a GameController simulator (tests only)
  double news_battery;            // a battery change this large is news
  double news_temperature_c;      // a hottest-joint change this large is news
  double news_obstacle_m;         // a nearest obstacle moving this far is news
};
const runtime::ParamTable<NodeParams>& node_table();

class TeamCommNode : public runtime::Node {
public:
  explicit TeamCommNode(runtime::NodeContext& ctx);
  ~TeamCommNode() override;
  // The team port it receives on now (0: none yet, no team number).
  int port() const { return bound_port_.load(); }

protected:
  void on_shutdown() override;

private:
  double now_s() const;
  void receive_loop();
  void on_game_state(const nao::GameState& g);
  void on_health(const nao::RobotHealth& h);
  void on_obstacles(const nao::ObstacleModel& m);
  void tick();
  void publish_status();
  bool news() const;

  NodeParams p_;
  BudgetPlanner planner_;
  TeammateTracker tracker_;
  runtime::Publication<nao::TeamMessages>& pub_;
  gamecontroller::UdpSocket tx_;        // unbound: sends from an ephemeral port
  gamecontroller::Endpoint broadcast_;  // broadcast_address, checked at start; the port per send
  bool game_mode_ = false;              // NAOSTACK_GAME_MODE=1 (the launcher's game mode)
  std::thread thread_;                  // owns the receiving socket, bound to want_port_
  std::atomic<bool> stop_{false};
  std::atomic<int> want_port_{0};
  std::atomic<int> bound_port_{0};

  // Under the node mutex.
  int team_ = 0;  // of the socket's port
  TeamMessage mine_;
  TeamMessage last_sent_;
  bool sent_once_ = false;
  bool identity_news_ = false;
  bool penalized_ = false;
  bool has_game_ = false;
  uint16_t budget_ = 0xffff;
  uint32_t sent_ = 0, send_failed_ = 0, held_penalized_ = 0;
  nao::TeamMessages msg_;
};

}  // namespace naostack::team_comm
