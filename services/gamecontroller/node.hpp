// gamecontroller: the bridge between the GameController and the robot's topics. Every accepted
// RoboCupGameControlData packet (UDP, port 3838) becomes game/state, with per-player penalty
// counts of this game and the reject counters; every return_period_s a RoboCupGameControlReturnData
// ("RGrt" v4) goes back to the GameController, with the fallen flag from this robot's team/health.
#pragma once

#include <array>
#include <atomic>
#include <thread>

#include "services/gamecontroller/gc_protocol.hpp"
#include "services/gamecontroller/udp_socket.hpp"
#include "services/runtime/node.hpp"

namespace naostack::gamecontroller {

// The node's parameters (config/gamecontroller.yaml; keys, limits and meaning: node_table()).
struct NodeParams {
  int version;                 // RoboCupGameControlData version accepted
  std::string listen_address;  // address to receive on
  int port;                    // GameController data port
  int return_port;             // GameController return port
  double return_period_s;      // return packet period
  bool send_returns;           // send return packets at all
};
const naostack::runtime::ParamTable<NodeParams>& node_table();

class GameControllerNode : public naostack::runtime::Node {
public:
  static constexpr size_t kMaxDatagram = 512;
  explicit GameControllerNode(naostack::runtime::NodeContext& ctx);
  ~GameControllerNode() override;
  uint16_t port() const { return socket_.local_port(); }
  // The team number packets are compared with now (the identity's; 0 until it arrived).
  int team_number()
  {
    std::lock_guard lock(mutex());
    return team_;
  }

protected:
  void on_shutdown() override;

private:
  void receive_loop();
  void handle(const uint8_t* data, long len, const Endpoint& from);
  void send_return();

  NodeParams p_;
  uint8_t version_;
  uint8_t team_ = 0;  // from nao/identity, under the node mutex
  uint8_t player_ = 0;

  naostack::runtime::Publication<nao::GameState>& state_pub_;
  UdpSocket socket_;
  UdpSocket return_socket_;
  std::thread thread_;
  std::atomic<bool> stop_{false};

  // Guarded by the node mutex.
  PenaltyCounter penalties_;
  nao::GameState state_;
  bool have_gc_ = false;
  Endpoint gc_;
  bool fallen_ = false;
};

}  // namespace naostack::gamecontroller
