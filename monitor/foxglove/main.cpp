// naostack-foxglove: the Foxglove WebSocket bridge on its own (naostack-monitor --foxglove PORT
// runs the same live bridge inside the monitor).
//   live:   every robot's topics from DDS (all partitions)
//   --log:  a naostack log file with play / pause / speed / seek from Foxglove
// Prints "listening ws://ADDR:PORT" on stdout when clients can connect, and its counters as one
// JSON line when it stops (SIGINT / SIGTERM).
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include "monitor/foxglove/live_bridge.hpp"
#include "monitor/foxglove/log_player.hpp"
#include "monitor/foxglove/ws_server.hpp"
#include "services/logger/idl_text.hpp"
#include "services/logger/log_reader.hpp"
#include "services/runtime/host.hpp"
#include "services/runtime/participant.hpp"

using namespace naostack;

namespace {

void usage(std::ostream& o)
{
  o << "usage: naostack-foxglove [options]\n"
       "Foxglove WebSocket bridge (foxglove.websocket.v1): open ws://ADDR:PORT in Foxglove.\n\n"
       "  --address ADDR      listen address (default 127.0.0.1)\n"
       "  --port N            port (default 8765; 0 = any free port)\n"
       "  --log FILE          serve a naostack log file (play, pause, speed, seek) instead of DDS\n"
       "  --play SPEED        log: start playing at once at SPEED (default: paused until Foxglove plays)\n"
       "  --queue-frames N    per client: queued frames before it goes latest-only (default 256)\n"
       "  --queue-mb N        per client: queued MiB before it goes latest-only (default 16)\n"
       "  --domain N          DDS domain id (default $NAOSTACK_DOMAIN or 0)\n"
       "  --profile NAME      participant profile: loopback | robot (default loopback)\n"
       "  --peer ADDR         discovery peer, e.g. a robot address (repeatable)\n"
       "  --config-dir DIR    config folder (default $NAOSTACK_CONFIG_DIR)\n";
}

}  // namespace

int main(int argc, char** argv)
{
  runtime::Host::block_signals();
  foxglove::ServerOptions so;
  runtime::ParticipantOptions po;
  po.robot = "foxglove";
  po.name = "naostack-foxglove";
  std::string log_file;
  double play_speed = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-foxglove: " << a << " needs " << what << "\n";
        std::exit(2);
      }
      return argv[++i];
    };
    auto number = [&](const char* what, double lo, double hi) {
      const std::string v = value(what);
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(d >= lo && d <= hi)) {
        std::cerr << "naostack-foxglove: " << a << " " << v << ": expected " << what << " in " << lo << ".." << hi
                  << "\n";
        std::exit(2);
      }
      return d;
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--address") {
      so.address = value("an address");
    } else if (a == "--port") {
      so.port = static_cast<uint16_t>(number("a port", 0, 65535));
    } else if (a == "--log") {
      log_file = value("a log file");
    } else if (a == "--play") {
      play_speed = number("a speed", 0.001, 1000);
    } else if (a == "--queue-frames") {
      so.max_queued_frames = static_cast<size_t>(number("a frame count", 1, 1e6));
    } else if (a == "--queue-mb") {
      so.max_queued_bytes = static_cast<size_t>(number("MiB", 1, 4096) * (1 << 20));
    } else if (a == "--domain") {
      po.domain = static_cast<int>(number("a domain id", 0, 232));
    } else if (a == "--profile") {
      po.profile = value("a profile name");
    } else if (a == "--peer") {
      po.peers.push_back(value("an address"));
    } else if (a == "--config-dir") {
      po.config_dir = value("a folder");
    } else {
      std::cerr << "naostack-foxglove: unknown argument " << a << "\n";
      usage(std::cerr);
      return 2;
    }
  }
  try {
    std::unique_ptr<foxglove::Server> server;
    std::unique_ptr<runtime::Participant> participant;
    std::unique_ptr<foxglove::LiveBridge> live;
    std::unique_ptr<foxglove::LogPlayer> player;
    std::string what;
    if (!log_file.empty()) {
      foxglove::LogSpan span;
      try {
        span = foxglove::scan_log(log_file);
      } catch (const logger::LogError& e) {
        throw std::runtime_error(log_file + ": " + e.what());
      }
      so.time = true;
      so.ranged_playback = true;
      so.data_start_ns = span.start_ns;
      so.data_end_ns = span.end_ns;
      so.name = "naostack log " + log_file;
      server = std::make_unique<foxglove::Server>(so);
      player = std::make_unique<foxglove::LogPlayer>(*server, log_file);
      if (play_speed > 0) player->play(static_cast<float>(play_speed));
      what = "log " + log_file + ", " + std::to_string(span.records) + " records";
    } else {
      so.name = "naostack live";
      participant = std::make_unique<runtime::Participant>(po);
      server = std::make_unique<foxglove::Server>(so);
      live = std::make_unique<foxglove::LiveBridge>(participant->dds(), *server, logger::idl_text());
      what = "live, domain " + std::to_string(participant->domain());
    }
    std::cout << "listening ws://" << so.address << ":" << server->port() << " (" << what << ")" << std::endl;

    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    while (sigwaitinfo(&set, nullptr) < 0) {
    }
    const auto s = server->stats();
    std::string extra;
    if (live) {
      const auto l = live->stats();
      extra = ",\"samples\":" + std::to_string(l.samples) + ",\"converted\":" + std::to_string(l.converted) +
              ",\"unknown_writer\":" + std::to_string(l.unknown_writer) +
              ",\"malformed\":" + std::to_string(l.malformed) + ",\"robots\":" + std::to_string(l.robots) +
              ",\"channels\":" + std::to_string(l.channels);
    }
    if (player) {
      const auto p = player->stats();
      extra = ",\"records_sent\":" + std::to_string(p.sent) + ",\"seeks\":" + std::to_string(p.seeks);
    }
    player.reset();
    live.reset();
    std::cout << "{\"clients\":" << s.clients << ",\"frames_queued\":" << s.frames_queued
              << ",\"frames_sent\":" << s.frames_sent << ",\"frames_dropped\":" << s.frames_dropped
              << ",\"latest_only_clients\":" << s.latest_only_now << extra << "}" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "naostack-foxglove: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
