// naostack-monitor: the team laptop's view of every robot (paper §5.1-5.2).
//   team/health from all partitions ("*"), liveliness per writer: a robot turns offline within 3 s;
//   perception topics (thumbnail, field boundary, visual/us obstacles, obstacle model) of the chosen
//   robot's partition; game/state; a web page with server-sent events on 127.0.0.1 (cpp-httplib),
//   or a terminal table with --text; the match protocol as CSV.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include <httplib.h>
#include <yaml-cpp/yaml.h>
#include <unistd.h>

#include "monitor/foxglove/live_bridge.hpp"
#include "monitor/monitor_state.hpp"
#include "services/logger/idl_text.hpp"
#include "services/runtime/host.hpp"
#include "services/runtime/node.hpp"
#include "services/runtime/params.hpp"
#include "services/team_comm/listener.hpp"

namespace fdds = eprosima::fastdds::dds;
using naostack::runtime::now_ns;

namespace naostack::monitor {
extern const char* const kIndexHtml;  // monitor/web/index.html, embedded at build time
}

namespace {

using naostack::monitor::MonitorState;

std::string handle_text(const fdds::InstanceHandle_t& h)
{
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < 16; ++i) {
    const unsigned b = h.value[i];
    s += hex[b >> 4];
    s += hex[b & 15];
  }
  return s;
}

// team/health reader: samples, and writers that stop asserting liveliness or disappear.
class HealthListener : public naostack::runtime::EventReaderListener {
public:
  HealthListener(naostack::runtime::Participant& p, MonitorState& state)
      : EventReaderListener(p.events(), naostack::topics::health.name), state_(state)
  {}
  void on_data_available(fdds::DataReader* reader) override
  {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        state_.on_health(sample_, handle_text(info.publication_handle), now_ns());
      } else if (info.instance_state != fdds::ALIVE_INSTANCE_STATE) {
        state_.on_writer_lost(handle_text(info.publication_handle), now_ns());
      }
    }
  }
  void on_liveliness_changed(fdds::DataReader* r, const fdds::LivelinessChangedStatus& s) override
  {
    EventReaderListener::on_liveliness_changed(r, s);
    if (s.alive_count_change < 0 || s.not_alive_count_change > 0) {
      state_.on_writer_lost(handle_text(s.last_publication_handle), now_ns());
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override
  {
    if (s.current_count_change < 0) state_.on_writer_lost(handle_text(s.last_publication_handle), now_ns());
  }

private:
  MonitorState& state_;
  nao::RobotHealth sample_;
};

// A reader of one perception topic; hands each valid sample to fn.
template <class T> class TopicListener : public naostack::runtime::EventReaderListener {
public:
  TopicListener(naostack::runtime::Participant& p, const naostack::topics::Topic<T>& topic,
                std::type_identity_t<std::function<void(const T&)>> fn)
      : EventReaderListener(p.events(), topic.name), fn_(std::move(fn)), sample_(std::make_unique<T>())
  {}
  void on_data_available(fdds::DataReader* reader) override
  {
    fdds::SampleInfo info;
    while (reader->take_next_sample(sample_.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) fn_(*sample_);
    }
  }

private:
  std::function<void(const T&)> fn_;
  std::unique_ptr<T> sample_;
};

// The perception readers of one robot's partition; rebuilt when another robot is chosen.
class Perception {
public:
  Perception(naostack::runtime::Participant& p, MonitorState& s, const std::string& robot) : p_(p)
  {
    add(naostack::topics::thumbnail, robot, [&s](const nao::Thumbnail& t) { s.on_thumbnail(t, now_ns()); });
    add(naostack::topics::field_boundary, robot,
        [&s](const nao::FieldBoundary& b) { s.on_field_boundary(b, now_ns()); });
    add(naostack::topics::visual_obstacles, robot,
        [&s](const nao::VisualObstacles& v) { s.on_visual_obstacles(v, now_ns()); });
    add(naostack::topics::us_obstacles, robot, [&s](const nao::UsObstacles& u) { s.on_us_obstacles(u, now_ns()); });
    add(naostack::topics::obstacle_model, robot,
        [&s](const nao::ObstacleModel& m) { s.on_obstacle_model(m, now_ns()); });
  }
  ~Perception()
  {
    for (auto* r : readers_) p_.destroy(r);
  }

private:
  template <class T>
  void add(const naostack::topics::Topic<T>& topic, const std::string& robot,
           std::type_identity_t<std::function<void(const T&)>> fn)
  {
    auto l = std::make_shared<TopicListener<T>>(p_, topic, std::move(fn));
    readers_.push_back(p_.create_reader(topic.name, topic.type_name, topic.profile, l.get(), robot));
    listeners_.push_back(l);
  }
  naostack::runtime::Participant& p_;
  std::vector<fdds::DataReader*> readers_;
  std::vector<std::shared_ptr<void>> listeners_;
};

void usage(std::ostream& o)
{
  o << "usage: naostack-monitor [options]\n"
       "Team laptop monitor: robot health table, live view of one robot, game state, match protocol.\n\n"
       "  --address ADDR     address the web page is served on (default from config/monitor.yaml: 127.0.0.1)\n"
       "  --port N           HTTP port (default from config)\n"
       "  --robot NAME       robot whose perception is shown (default: the first one seen)\n"
       "  --text             terminal table instead of the web page\n"
       "  --foxglove PORT    also every robot's topics for Foxglove (ws://ADDR:PORT, foxglove.websocket.v1)\n"
       "  --foxglove-address ADDR  its listen address (default 127.0.0.1)\n"
       "  --protocol FILE    match protocol CSV (events appended; default from config)\n"
       "  --domain N         DDS domain id (default $NAOSTACK_DOMAIN or 0)\n"
       "  --profile NAME     participant profile: loopback | robot (default loopback)\n"
       "  --peer ADDR        discovery peer, e.g. a robot address (repeatable)\n"
       "  --config-dir DIR   config folder (default $NAOSTACK_CONFIG_DIR)\n"
       "  --game-mode        SPL game: no DDS at all; the robots from their team messages only\n"
       "                     (also NAOSTACK_GAME_MODE=1); with --team N (default robots.yaml's),\n"
       "                     --team-port N (default 10000 + team), --robots FILE (names by address)\n";
}

// The team and each robot's name by address, from robots.yaml (names for overheard robots).
struct RobotNames {
  int team = 0;
  std::map<std::string, std::string> by_address;
};
RobotNames robot_names(const std::filesystem::path& file)
{
  RobotNames out;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return out;
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    if (root["team_number"]) out.team = root["team_number"].as<int>();
    for (const auto& r : root["robots"]) {
      if (r["address"] && r["name"]) out.by_address[r["address"].as<std::string>()] = r["name"].as<std::string>();
    }
  } catch (const std::exception& e) {
    std::cerr << "naostack-monitor: " << file.string() << ": " << e.what() << " (robots named by player)\n";
  }
  return out;
}

// Game mode: a thread that hears the team port (receive only) and feeds the state.
class Overhearing {
public:
  Overhearing(naostack::monitor::MonitorState& state, uint8_t team, uint16_t port,
              std::map<std::string, std::string> names)
      : state_(state), names_(std::move(names)), listener_(team, port)
  {
    thread_ = std::thread([this] { run(); });
  }
  ~Overhearing()
  {
    stop_ = true;
    thread_.join();
  }
  uint16_t port() const { return listener_.port(); }

private:
  void run()
  {
    while (!stop_) {
      const auto h = listener_.poll(100, naostack::runtime::now_ns() * 1e-9);
      if (!h || !h->result.ok()) continue;
      const auto& m = h->result.message;
      const auto& mate = listener_.tracker().teammate(m.player);
      naostack::monitor::Overheard o;
      o.team = m.team;
      o.player = m.player;
      o.goalkeeper = m.goalkeeper;
      o.fallen = m.fallen;
      o.battery = m.battery;
      o.hottest_c = m.hottest_joint_c;
      o.trouble = m.trouble;
      o.build_id = m.build_id;
      o.received = mate.received;
      o.lost = mate.lost;
      o.from = h->address;
      const auto it = names_.find(h->address);
      state_.on_overheard(it != names_.end() ? it->second : "player " + std::to_string(m.player), o,
                          naostack::runtime::now_ns());
    }
  }
  naostack::monitor::MonitorState& state_;
  std::map<std::string, std::string> names_;
  naostack::team_comm::TeamListener listener_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

int main(int argc, char** argv)
{
  using namespace naostack;
  // First: a SIGINT/SIGTERM is held from here on until the main loop takes it (see naostack-node).
  runtime::Host::block_signals();
  runtime::ParticipantOptions popt;
  popt.robot = "monitor";
  popt.name = "naostack-monitor";
  std::string address, robot, protocol_path, robots_file;
  int port = -1, team = 0, team_port = 0, foxglove_port = -1;
  std::string foxglove_address = "127.0.0.1";
  bool text = false, have_protocol = false;
  const char* gm = std::getenv("NAOSTACK_GAME_MODE");
  bool game_mode = gm && std::string(gm) == "1";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-monitor: " << a << " needs " << what << "\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(std::cout);
      return 0;
    } else if (a == "--address") {
      address = value("an address");
    } else if (a == "--port") {
      port = std::atoi(value("a port").c_str());
    } else if (a == "--robot") {
      robot = value("a robot name");
    } else if (a == "--text") {
      text = true;
    } else if (a == "--foxglove") {
      foxglove_port = std::atoi(value("a port").c_str());
      if (foxglove_port < 0 || foxglove_port > 65535) {
        std::cerr << "naostack-monitor: --foxglove " << argv[i] << ": expected a port 0..65535\n";
        return 2;
      }
    } else if (a == "--foxglove-address") {
      foxglove_address = value("an address");
    } else if (a == "--protocol") {
      protocol_path = value("a file");
      have_protocol = true;
    } else if (a == "--domain") {
      popt.domain = std::atoi(value("a number").c_str());
    } else if (a == "--profile") {
      popt.profile = value("a profile name");
    } else if (a == "--peer") {
      popt.peers.push_back(value("an address"));
    } else if (a == "--config-dir") {
      popt.config_dir = value("a folder");
    } else if (a == "--game-mode") {
      game_mode = true;
    } else if (a == "--team") {
      team = std::atoi(value("a team number").c_str());
    } else if (a == "--team-port") {
      team_port = std::atoi(value("a port").c_str());
    } else if (a == "--robots") {
      robots_file = value("a robots.yaml");
    } else {
      std::cerr << "naostack-monitor: unknown argument " << a << "\n";
      usage(std::cerr);
      return 2;
    }
  }
  try {
    const auto dir = popt.config_dir.empty() ? runtime::config_dir() : popt.config_dir;
    auto params = runtime::Params::load(dir / "monitor.yaml");
    monitor::MonitorConfig mc;
    mc.offline_after_s = params.get<double>("offline_after_s");
    mc.overheard_offline_after_s = params.get<double>("overheard_offline_after_s");
    mc.max_robots = params.get<uint32_t>("max_robots");
    const std::string cfg_protocol = params.get<std::string>("protocol_csv");
    mc.protocol_path = have_protocol ? protocol_path : cfg_protocol;
    if (address.empty()) address = params.get<std::string>("address");
    const int cfg_port = params.get<int>("port");
    if (port < 0) port = cfg_port;
    const int max_clients = params.get<int>("max_event_clients");
    const double push_interval_s = params.get<double>("push_interval_s");
    params.check_all_used();
    if (port <= 0 || port > 65535) throw runtime::ParamError(params.origin(), "port", "expected 1..65535");
    if (max_clients < 1 || max_clients > 256)
      throw runtime::ParamError(params.origin(), "max_event_clients", "expected 1..256");

    MonitorState state(mc);
    // Game mode (SPL games): no DDS participant at all, only a receive-only socket on the team
    // port; every row comes from the robots' team messages.
    std::unique_ptr<runtime::Participant> participant_ptr;
    std::unique_ptr<HealthListener> health_listener;
    std::unique_ptr<TopicListener<nao::GameState>> game_listener;
    eprosima::fastdds::dds::DataReader* health_reader = nullptr;
    eprosima::fastdds::dds::DataReader* game_reader = nullptr;
    std::unique_ptr<Overhearing> overhearing;
    if (game_mode) {
      const auto robots = robot_names(robots_file.empty() ? dir / "robots.yaml" : std::filesystem::path(robots_file));
      if (team == 0) team = robots.team;
      if (team < 1 || team > 255)
        throw std::runtime_error("--game-mode needs the team number (--team N or robots.yaml)");
      overhearing = std::make_unique<Overhearing>(state, static_cast<uint8_t>(team), static_cast<uint16_t>(team_port),
                                                  robots.by_address);
      std::cerr << "naostack-monitor: game mode: no DDS; listening to team " << team << "'s messages on port "
                << overhearing->port() << "\n";
    } else {
      participant_ptr = std::make_unique<runtime::Participant>(popt);
      auto& participant = *participant_ptr;
      health_listener = std::make_unique<HealthListener>(participant, state);
      health_reader = participant.create_reader(topics::health.name, topics::health.type_name, topics::health.profile,
                                                health_listener.get(), "*");
      game_listener = std::make_unique<TopicListener<nao::GameState>>(participant, topics::game_state,
                                                                      [&state](const nao::GameState& g) {
                                                                        state.on_game_state(g, now_ns());
                                                                      });
      game_reader = participant.create_reader(topics::game_state.name, topics::game_state.type_name,
                                              topics::game_state.profile, game_listener.get(), "*");
    }
    // The Foxglove bridge: every robot's topics, on a server of its own.
    std::unique_ptr<foxglove::Server> fox_server;
    std::unique_ptr<foxglove::LiveBridge> fox_bridge;
    if (foxglove_port >= 0) {
      if (!participant_ptr) throw std::runtime_error("--foxglove needs DDS: it cannot run with --game-mode");
      foxglove::ServerOptions fo;
      fo.address = foxglove_address;
      fo.port = static_cast<uint16_t>(foxglove_port);
      fo.name = "naostack-monitor";
      fox_server = std::make_unique<foxglove::Server>(fo);
      fox_bridge = std::make_unique<foxglove::LiveBridge>(participant_ptr->dds(), *fox_server, logger::idl_text());
      std::cerr << "naostack-monitor: foxglove ws://" << foxglove_address << ":" << fox_server->port() << "/\n";
    }
    std::unique_ptr<Perception> perception;
    std::string perception_robot;

    std::atomic<bool> stopping{false};
    std::atomic<uint64_t> next_stream{0};
    std::unique_ptr<httplib::Server> server;
    std::thread server_thread;
    std::atomic<bool> server_done{false};
    if (!text) {
      server = std::make_unique<httplib::Server>();
      const int threads = max_clients + 8;
      server->new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
      server->set_keep_alive_timeout(2);
      server->Get("/", [](const httplib::Request&, httplib::Response& res) {
        res.set_content(monitor::kIndexHtml, "text/html; charset=utf-8");
      });
      server->Get("/api/state", [&state](const httplib::Request&, httplib::Response& res) {
        res.set_header("Cache-Control", "no-store");
        res.set_content(state.json(now_ns()), "application/json");
      });
      server->Get("/api/protocol.csv", [&state](const httplib::Request&, httplib::Response& res) {
        res.set_header("Content-Disposition", "attachment; filename=\"match_protocol_summary.csv\"");
        res.set_content(state.protocol_csv(), "text/csv");
      });
      server->Post("/api/select", [&state](const httplib::Request& req, httplib::Response& res) {
        const std::string r = req.has_param("robot") ? req.get_param_value("robot") : req.body;
        if (!state.select(r)) {
          res.status = 404;
          res.set_content("no robot of that name\n", "text/plain");
          return;
        }
        res.set_content("ok\n", "text/plain");
      });
      const int push_ms = static_cast<int>(push_interval_s * 1000);
      server->Get("/events", [&, push_ms](const httplib::Request&, httplib::Response& res) {
        // At most max_event_clients streams: a new page (a reload) never gets refused (an
        // EventSource does not retry after an error status); the oldest stream is ended instead.
        const uint64_t id = next_stream++;
        res.set_header("Cache-Control", "no-store");
        auto seen = std::make_shared<uint64_t>(0);
        res.set_chunked_content_provider("text/event-stream", [&, id, seen, push_ms](size_t, httplib::DataSink& sink) {
          // Send the whole state when it changed, at most once per push_interval_s; else a
          // comment line every 250 ms, whose failing write tells us the page was closed or
          // reloaded, so its thread is free again at once.
          if (stopping || id + static_cast<uint64_t>(max_clients) < next_stream) return false;
          if (*seen != 0) std::this_thread::sleep_for(std::chrono::milliseconds(push_ms));
          const uint64_t v = state.wait_change(*seen, 250);
          if (stopping) return false;
          if (v == *seen) return sink.write(": hb\n\n", 6);
          *seen = v;
          std::string msg = "event: state\ndata: " + state.json(now_ns()) + "\n\n";
          return sink.write(msg.data(), msg.size());
        });
      });
      if (!server->bind_to_port(address, port)) {
        throw std::runtime_error("cannot listen on " + address + ":" + std::to_string(port));
      }
      server_thread = std::thread([&] {
        server->listen_after_bind();
        server_done = true;
      });
      std::cerr << "naostack-monitor: http://" << address << ":" << port << "/ ("
                << (participant_ptr ? "domain " + std::to_string(participant_ptr->domain()) : std::string("game mode"))
                << ")\n";
    }

    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    const timespec tick{0, 100 * 1000 * 1000};
    uint64_t last_text = 0;
    while (true) {
      if (sigtimedwait(&set, nullptr, &tick) > 0) break;
      const uint64_t now = now_ns();
      state.tick(now);
      if (!robot.empty() && state.selected() != robot) state.select(robot);  // --robot, once it is seen
      if (state.selected() == robot) robot.clear();
      const std::string want = state.selected();
      if (want != perception_robot) {
        perception.reset();
        perception_robot = want;
        if (!want.empty() && participant_ptr) perception = std::make_unique<Perception>(*participant_ptr, state, want);
      }
      if (text && now - last_text >= 1000000000ull) {
        last_text = now;
        std::string t = state.text(now);
        if (isatty(STDOUT_FILENO)) t = "\033[H\033[2J" + t;
        std::fwrite(t.data(), 1, t.size(), stdout);
        std::fflush(stdout);
      }
    }
    stopping = true;
    if (server) {
      // httplib's stop() does nothing until the accept loop runs: a stop right after the start
      // (issue 20) would leave the server thread in accept() for good.
      while (!server->is_running() && !server_done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      server->stop();
      if (server_thread.joinable()) server_thread.join();
    }
    fox_bridge.reset();
    fox_server.reset();
    perception.reset();
    overhearing.reset();
    if (participant_ptr) {
      participant_ptr->destroy(game_reader);
      participant_ptr->destroy(health_reader);
    }
  } catch (const std::exception& e) {
    std::cerr << "naostack-monitor: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
