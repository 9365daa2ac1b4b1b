#include "services/team_comm/listener.hpp"

#include <array>

namespace naostack::team_comm {

TeamListener::TeamListener(uint8_t team, uint16_t port, const std::string& address) : tracker_(team, 0)
{
  socket_.bind(gamecontroller::make_endpoint(address, port ? port : static_cast<uint16_t>(kTeamPortBase + team),
                                             "team message listen address"));
}

std::optional<TeamListener::Heard> TeamListener::poll(int timeout_ms, double now_s)
{
  std::array<uint8_t, 512> buf{};
  gamecontroller::Endpoint from;
  const long n = socket_.receive(buf.data(), buf.size(), from, timeout_ms);
  if (n == 0 || n == -1) return std::nullopt;
  Heard h;
  h.result = tracker_.receive(buf.data(), n < 0 ? 0 : static_cast<size_t>(n), now_s);
  h.from = from.str();
  h.address = h.from.substr(0, h.from.rfind(':'));
  return h;
}

}  // namespace naostack::team_comm
