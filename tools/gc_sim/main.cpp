// naostack-gc-sim: a GameController stand-in (game.hpp) for tests and the sim. Broadcasts
// RoboCupGameControlData at 2 Hz, counts the team's messages against its budget on the team port,
// takes return packets, and prints one JSON report at the end of the game (or on SIGTERM/SIGINT).
//
//   naostack-gc-sim [--team 5] [--opponent 6] [--players 5] [--speed 20] [--seed 1]
//                   [--broadcast 127.255.255.255] [--port 3838] [--return-port 3939]
//                   [--team-port 0 (10000 + team)] [--goals 2] [--penalties-per-min 1]
//                   [--half-s 600] [--version 18] [--report FILE] [--linger S]
#include <poll.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <thread>

#include "services/gamecontroller/gc_protocol.hpp"
#include "services/gamecontroller/udp_socket.hpp"
#include "services/runtime/clock.hpp"
#include "tools/gc_sim/game.hpp"

namespace gc = naostack::gamecontroller;
using naostack::gc_sim::Game;
using naostack::gc_sim::GameOptions;

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int)
{
  g_stop = 1;
}

double real_now_s()
{
  return static_cast<double>(naostack::runtime::now_ns()) * 1e-9;
}

}  // namespace

int main(int argc, char** argv)
{
  GameOptions o;
  double speed = 1.0, linger_s = 1.0;
  std::string broadcast = "127.255.255.255", report_file;
  int port = gc::kDataPort, return_port = gc::kReturnPort, team_port = 0;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto val = [&]() -> std::string {
        if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
        return argv[++i];
      };
      if (a == "--team")
        o.team = std::stoi(val());
      else if (a == "--opponent")
        o.opponent = std::stoi(val());
      else if (a == "--players")
        o.players = std::stoi(val());
      else if (a == "--speed")
        speed = std::stod(val());
      else if (a == "--seed")
        o.seed = static_cast<uint32_t>(std::stoul(val()));
      else if (a == "--broadcast")
        broadcast = val();
      else if (a == "--port")
        port = std::stoi(val());
      else if (a == "--return-port")
        return_port = std::stoi(val());
      else if (a == "--team-port")
        team_port = std::stoi(val());
      else if (a == "--goals")
        o.goals_per_half = std::stoi(val());
      else if (a == "--penalties-per-min")
        o.penalties_per_min = std::stod(val());
      else if (a == "--half-s")
        o.half_s = std::stod(val());
      else if (a == "--version")
        o.version = static_cast<uint8_t>(std::stoi(val()));
      else if (a == "--report")
        report_file = val();
      else if (a == "--linger")
        linger_s = std::stod(val());
      else if (a == "--help" || a == "-h") {
        std::cout << "usage: naostack-gc-sim [--team N] [--opponent N] [--players N] [--speed X] [--seed N]\n"
                     "  [--broadcast ADDR] [--port N] [--return-port N] [--team-port N] [--goals N]\n"
                     "  [--penalties-per-min X] [--half-s S] [--version 18|20] [--report FILE] [--linger S]\n";
        return 0;
      } else {
        throw std::runtime_error("unknown option " + a);
      }
    }
    if (o.team < 1 || o.team > 255 || o.players < 1 || o.players > gc::kMaxPlayers || !(speed >= 1 && speed <= 100))
      throw std::runtime_error("--team 1..255, --players 1..20, --speed 1..100");
    if (!gc::layout_for(o.version)) throw std::runtime_error("--version: 18 or 20");
    if (team_port == 0) team_port = 10000 + o.team;

    signal(SIGTERM, on_signal);
    signal(SIGINT, on_signal);
    gc::UdpSocket data, team, returns;
    const gc::Endpoint to = gc::make_endpoint(broadcast, static_cast<uint16_t>(port), "--broadcast");
    team.bind(gc::make_endpoint("0.0.0.0", static_cast<uint16_t>(team_port), "team port"));
    returns.bind(gc::make_endpoint("0.0.0.0", static_cast<uint16_t>(return_port), "return port"));
    Game game(o);
    std::cerr << "naostack-gc-sim: team " << o.team << " (" << o.players << " players) vs " << o.opponent << ", to "
              << to.str() << ", team port " << team_port << ", speed " << speed << "x\n";
    double last = real_now_s(), next_packet = last, next_log = last, end_at = -1;
    uint8_t buf[1024];
    while (!g_stop) {
      const double now = real_now_s();
      game.advance((now - last) * speed, now);
      last = now;
      if (game.finished() && end_at < 0) end_at = now + linger_s;
      if (end_at >= 0 && now >= end_at) break;
      if (now >= next_packet) {
        uint8_t pkt[256];
        const size_t n = gc::encode(game.packet(), pkt, sizeof pkt);
        data.send_to(to, pkt, n);
        next_packet += 0.5;
      }
      if (now >= next_log) {
        const auto& r = game.report();
        std::cerr << "naostack-gc-sim: state " << int(game.state()) << ", budget " << r.budget_left << ", messages "
                  << r.messages << "\n";
        next_log += 1.0;
      }
      pollfd fds[2] = {{team.fd(), POLLIN, 0}, {returns.fd(), POLLIN, 0}};
      if (::poll(fds, 2, 20) <= 0) continue;
      gc::Endpoint from;
      if (fds[0].revents & POLLIN) {
        const long n = team.receive(buf, sizeof buf, from, 0);
        if (n > 0 || n == -2) game.team_message(buf, n > 0 ? static_cast<size_t>(n) : 0, real_now_s());
      }
      if (fds[1].revents & POLLIN) {
        const long n = returns.receive(buf, sizeof buf, from, 0);
        if (n > 0) game.return_packet(buf, static_cast<size_t>(n));
      }
    }
    const std::string json = game.report().json();
    std::cout << json << std::endl;
    if (!report_file.empty()) std::ofstream(report_file) << json << "\n";
  } catch (const std::exception& e) {
    std::cerr << "naostack-gc-sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
