// A listener on a team's port (10000 + team, SPL rules) that only receives: the laptop in game
// mode (naostack-monitor --game-mode) and `naostack replace` hear the robots' team messages with
// it and never send. Plain C++, no DDS.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "services/gamecontroller/udp_socket.hpp"
#include "services/team_comm/tracker.hpp"

namespace naostack::team_comm {

class TeamListener {
public:
  // `port` 0: kTeamPortBase + team. Throws std::runtime_error naming the address when it cannot bind.
  explicit TeamListener(uint8_t team, uint16_t port = 0, const std::string& address = "0.0.0.0");

  struct Heard {
    UnpackResult result;  // accepted or why not
    std::string from;     // sender "a.b.c.d:port"
    std::string address;  // sender "a.b.c.d"
  };
  // Waits up to timeout_ms for one datagram and feeds it to the tracker at `now_s`; nullopt when
  // none came.
  std::optional<Heard> poll(int timeout_ms, double now_s);
  const TeammateTracker& tracker() const { return tracker_; }
  uint16_t port() const { return socket_.local_port(); }

private:
  gamecontroller::UdpSocket socket_;
  TeammateTracker tracker_;
};

}  // namespace naostack::team_comm
