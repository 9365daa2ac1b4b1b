// gamecontroller: the bridge between the GameController (UDP) and the robot's topics.
//   in:  RoboCupGameControlData on UDP <port> (3838, broadcast), version from config
//        team/health (own robot) for the "fallen" flag of the return packet
//   out: game/state (nao::GameState, latched) on every accepted packet, with per-player
//        penalty counts of this game and the bridge's reject counters
//        RoboCupGameControlReturnData ("RGrt" v4) to the GameController's address, port
//        <return_port>, every return_period_s
#pragma once

#include <array>
#include <atomic>
#include <thread>

#include "services/gamecontroller/gc_protocol.hpp"
#include "services/gamecontroller/udp_socket.hpp"
#include "services/runtime/node.hpp"

namespace naostack::gamecontroller {

class GameControllerNode : public naostack::runtime::Node {
public:
  static constexpr size_t kMaxDatagram = 512;
  explicit GameControllerNode(naostack::runtime::NodeContext& ctx);
  ~GameControllerNode() override;
  uint16_t port() const { return socket_.local_port(); }

protected:
  void on_shutdown() override;

private:
  void receive_loop();
  void handle(const uint8_t* data, long len, const Endpoint& from);
  void send_return();

  // Parameters (config/gamecontroller.yaml).
  uint8_t version_;
  uint8_t team_;
  uint8_t player_;
  uint16_t return_port_;
  bool send_returns_;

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
  std::array<uint64_t, 5> reject_log_{};
};

}  // namespace naostack::gamecontroller
