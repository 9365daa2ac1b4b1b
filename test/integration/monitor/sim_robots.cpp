// naostack-sim-robots: simulated robots for the monitor tests. Each robot is its own DDS
// participant in its own partition (as on the field), publishing nao::RobotHealth at 1 Hz and,
// with --perception, thumbnails, field boundary, obstacles and a us grid at 10 Hz.
//   naostack-sim-robots --robot NAME [--robot NAME2 ...] | --count N --prefix P
//     [--player N] [--team N] [--battery X] [--falls-every S] [--garbage] [--nan] [--perception] [--game]
//     [--restarts N] [--restarts-window N] [--not-ready NAME:STATE ...]  (the launcher's view, as
//     health folds it; STATE a ProcessStatus state name; without these: no launcher)
// Prints "ready" on stdout once every writer exists; runs until SIGTERM/SIGINT.
#include <cmath>
#include <csignal>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "services/runtime/host.hpp"
#include "services/runtime/node.hpp"

using namespace naostack;

namespace {

struct Options {
  std::vector<std::string> robots;
  int player = 1;
  int team = 5;
  float battery = 0.75f;
  double falls_every_s = 0;
  bool garbage = false;
  bool nan = false;
  bool perception = false;
  bool game = false;
  bool launcher = false;
  uint32_t restarts = 0;
  uint32_t restarts_window = 0;
  std::vector<std::pair<std::string, uint8_t>> not_ready;
};

uint8_t process_state(const std::string& name)
{
  static const char* names[] = {"stopped", "starting", "ready", "backoff", "failed", "missing"};
  for (uint8_t i = 0; i < std::size(names); ++i) {
    if (name == names[i]) return i;
  }
  std::cerr << "naostack-sim-robots: unknown process state " << name << "\n";
  std::exit(2);
}

std::string garbage_text(std::mt19937& rng, size_t n)
{
  // Invalid UTF-8, control characters, markup and quotes: everything a page must not trust.
  static const std::string bits[] = {"<script>alert(1)</script>",
                                     "\"",
                                     "\\",
                                     "\xff\xfe",
                                     "\xc3",
                                     "\x01\x02\x1b[2J",
                                     "&amp;",
                                     "</td>",
                                     "=HYPERLINK()",
                                     "\xe2\x82",
                                     "\n\r\t",
                                     "\xf0\x9f\x98\x80"};
  std::string s;
  while (s.size() < n) {
    s += bits[rng() % std::size(bits)];
    s += static_cast<char>(rng() % 256);
  }
  return s.substr(0, n);
}

class SimRobot : public runtime::Node {
public:
  SimRobot(runtime::NodeContext& ctx, const Options& o, int index)
      : Node(ctx), o_(o), index_(index), rng_(static_cast<unsigned>(index * 7919 + 1)), health_(publish(topics::health))
  {
    if (o.perception) {
      thumb_ = &publish(topics::thumbnail);
      boundary_ = &publish(topics::field_boundary);
      visual_ = &publish(topics::visual_obstacles);
      us_ = &publish(topics::us_obstacles);
      model_ = &publish(topics::obstacle_model);
      every(std::chrono::milliseconds(100), [this] { perception(); });
    }
    if (o.game) {
      game_ = &publish(topics::game_state);
      every(std::chrono::milliseconds(500), [this] { game(); });
    }
    every(std::chrono::seconds(1), [this] { tick(); });
    tick();
  }

private:
  void tick()
  {
    nao::RobotHealth h;
    const double t = (runtime::now_ns() - start_) * 1e-9;
    h.robot_name(robot());
    h.player_number(static_cast<uint8_t>(o_.player + index_));
    h.team_number(static_cast<uint8_t>(o_.team));
    h.battery_charge(o_.battery);
    h.battery_current_a(-1.5f);
    h.battery_charging(false);
    h.battery_temperature_c(33.f);
    for (size_t j = 0; j < nao::JOINT_COUNT; ++j) h.joint_temperature_c()[j] = 35.f + static_cast<float>(j);
    h.hottest_joint(nao::JOINT_COUNT - 1);
    h.cpu_temperature_c(58.5f);
    h.load_1min(1.25f);
    h.memory_used_mb(1200.f);
    h.memory_total_mb(3800.f);
    nao::TopicStats ts;
    ts.topic("hal_nao:nao/sensors");
    ts.output(true);
    ts.rate_hz(83.3f);
    ts.handler_mean_us(4.f);
    h.topics().push_back(ts);
    ts.topic("camera:nao/camera/upper");
    ts.rate_hz(30.f);
    h.topics().push_back(ts);
    h.lost_frames(3);
    h.camera_dropped(7);
    h.cameras_enabled(2);
    h.cameras_streaming(1);
    h.logger_fill(0.25f);
    h.falls(o_.falls_every_s > 0 ? static_cast<uint32_t>(t / o_.falls_every_s) : 0);
    h.software_version("sim0123456789");
    h.config_hash("00aa11bb22cc33dd");
    h.uptime_s(static_cast<float>(t));
    if (o_.battery < 0.2f) {
      h.warnings(nao::WARN_BATTERY_LOW);
      h.warning_names().push_back("battery_low");
    }
    // The launcher's view as health reports it (thresholds as config/health.yaml's defaults).
    h.launcher_age_s(o_.launcher ? 0.5f : std::nanf(""));
    h.restarts(o_.restarts);
    h.restarts_window(o_.restarts_window);
    h.restarts_window_s(60.f);
    for (const auto& [name, state] : o_.not_ready) {
      h.not_ready().push_back(name);
      h.not_ready_states().push_back(state);
    }
    if (o_.restarts_window > 1) {
      h.warnings(h.warnings() | nao::WARN_RESTARTS);
      h.warning_names().push_back("restarts");
    }
    for (const auto& p : o_.not_ready) {
      if (p.second != nao::PROCESS_FAILED) continue;
      h.warnings(h.warnings() | nao::WARN_PROCESS_FAILED);
      h.warning_names().push_back("process_failed");
      break;
    }
    if (o_.nan) {
      const float n = std::nanf("");
      h.battery_charge(n);
      h.battery_current_a(n);
      h.battery_temperature_c(std::numeric_limits<float>::infinity());
      for (auto& j : h.joint_temperature_c()) j = n;
      h.cpu_temperature_c(n);
      h.load_1min(-std::numeric_limits<float>::infinity());
      h.memory_used_mb(n);
      h.memory_total_mb(n);
      h.logger_fill(n);
      h.uptime_s(n);
      for (auto& tt : h.topics()) tt.rate_hz(n);
    }
    if (o_.garbage) {
      h.robot_name(garbage_text(rng_, 32));
      h.software_version(garbage_text(rng_, 48));
      h.config_hash(garbage_text(rng_, 24));
      h.hottest_joint(200);
      h.player_number(255);
      h.warnings(0xffffffffu);
      h.warning_names().clear();
      for (int i = 0; i < 16; ++i) h.warning_names().push_back(garbage_text(rng_, 32));
      // Every not-ready slot full of garbage, with fewer (and unknown) states than names.
      h.launcher_age_s(-std::numeric_limits<float>::infinity());
      h.restarts(0xffffffffu);
      h.not_ready().clear();
      h.not_ready_states().clear();
      for (int i = 0; i < 32; ++i) h.not_ready().push_back(garbage_text(rng_, 32));
      for (int i = 0; i < 20; ++i) h.not_ready_states().push_back(static_cast<uint8_t>(rng_()));
      // The largest sample there is: 64 topics with 64-byte names (about 6 KB, more than the
      // health flow controller's 5000 bytes per period, so it must be sent in fragments).
      while (h.topics().size() < 64) h.topics().push_back(h.topics().front());
      for (auto& tt : h.topics()) tt.topic(garbage_text(rng_, 64));
    }
    health_.publish(h);
  }

  void perception()
  {
    // A synthetic upper-camera picture: sky/background above the field boundary, green field with
    // a white line below, one dark robot standing at the obstacle's foot point.
    const float phase = static_cast<float>(std::sin((runtime::now_ns() - start_) * 1e-9));
    nao::Thumbnail th;
    th.camera(0);
    th.width(40);
    th.height(60);
    th.pixels().resize(40 * 60);
    auto pack = [](int y, int cb, int cr) {
      return static_cast<uint16_t>(((y >> 2) << 10) | ((cb >> 3) << 5) | (cr >> 3));
    };
    const float obstacle_u = 400 + 40 * phase;
    for (int r = 0; r < 60; ++r) {
      for (int c = 0; c < 40; ++c) {
        const float u = c * 16 + 8.f, v = r * 8 + 4.f;
        const float boundary_v = 150 + 20 * std::sin(u / 640 * 3.14159f);
        uint16_t p = pack(150, 140, 120);                                                    // background
        if (v > boundary_v) p = pack(95, 95, 100);                                           // green
        if (v > boundary_v && std::fabs(v - (300 + 0.1f * u)) < 6) p = pack(230, 128, 128);  // line
        if (std::fabs(u - obstacle_u) < 40 && v > 210 && v < 330) p = pack(40, 128, 128);    // robot
        th.pixels()[r * 40 + c] = p;
      }
    }
    thumb_->publish(th);

    nao::FieldBoundary b;
    b.camera(0);
    b.valid(true);
    for (int u = 0; u <= 640; u += 40) {
      nao::Point2 p;
      p.x(static_cast<float>(u));
      p.y(150 + 20 * std::sin(u / 640.f * 3.14159f));
      b.hull_image().push_back(p);
      b.spots_image().push_back(p);
      nao::Point2 f;
      f.x(3.f);
      f.y(2.f - u / 160.f);
      b.hull_field_m().push_back(f);
    }
    boundary_->publish(b);

    nao::VisualObstacles vo;
    vo.camera(0);
    nao::VisualObstacle o;
    o.foot_image().x(obstacle_u);
    o.foot_image().y(330);
    o.foot_field_m().x(1.2f);
    o.foot_field_m().y(-0.4f - 0.1f * phase);
    o.width_m(0.4f);
    o.height_m(0.6f);
    vo.obstacles().push_back(o);
    visual_->publish(vo);

    nao::UsObstacles us;
    nao::UsObstacle uo;
    uo.center_m().x(0.8f);
    uo.center_m().y(0.3f);
    uo.covariance().xx(0.01f);
    uo.covariance().yy(0.02f);
    uo.cells(6);
    us.obstacles().push_back(uo);
    us.grid_cells(80);
    us.cell_size_m(0.034f);
    us.grid().assign(80 * 80, 0);
    for (int dr = -2; dr <= 2; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int row = 40 + static_cast<int>(0.3f / 0.034f) + dr, col = 40 + static_cast<int>(0.8f / 0.034f) + dc;
        us.grid()[row * 80 + col] = 12;
      }
    }
    us_->publish(us);

    nao::ObstacleModel m;
    nao::TrackedObstacle a;
    a.id(1);
    a.position_m().x(0.8f);
    a.position_m().y(0.3f);
    a.sources(nao::SOURCE_SONAR);
    m.obstacles().push_back(a);
    a.id(2);
    a.position_m().x(1.2f);
    a.position_m().y(-0.4f);
    a.sources(nao::SOURCE_VISION);
    m.obstacles().push_back(a);
    model_->publish(m);
  }

  void game()
  {
    nao::GameState g;
    g.version(18);
    g.players_per_team(5);
    g.state(3);  // playing
    g.first_half(1);
    g.secs_remaining(static_cast<int16_t>(600 - (runtime::now_ns() - start_) / 1000000000ull));
    g.teams()[0].team_number(static_cast<uint8_t>(o_.team));
    g.teams()[0].score(2);
    g.teams()[1].team_number(24);
    g.teams()[1].score(1);
    // Player 2 of our team is penalized from 5 s on: one penalty in the protocol.
    if (runtime::now_ns() - start_ > 5000000000ull) g.teams()[0].players()[1].penalty(5);
    game_->publish(g);
  }

  const Options& o_;
  int index_;
  std::mt19937 rng_;
  uint64_t start_ = runtime::now_ns();
  runtime::Publication<nao::RobotHealth>& health_;
  runtime::Publication<nao::Thumbnail>* thumb_ = nullptr;
  runtime::Publication<nao::FieldBoundary>* boundary_ = nullptr;
  runtime::Publication<nao::VisualObstacles>* visual_ = nullptr;
  runtime::Publication<nao::UsObstacles>* us_ = nullptr;
  runtime::Publication<nao::ObstacleModel>* model_ = nullptr;
  runtime::Publication<nao::GameState>* game_ = nullptr;
};

}  // namespace

int main(int argc, char** argv)
{
  Options o;
  int count = 0;
  std::string prefix = "robot";
  int domain = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto v = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "naostack-sim-robots: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--robot")
      o.robots.push_back(v());
    else if (a == "--count")
      count = std::atoi(v().c_str());
    else if (a == "--prefix")
      prefix = v();
    else if (a == "--player")
      o.player = std::atoi(v().c_str());
    else if (a == "--team")
      o.team = std::atoi(v().c_str());
    else if (a == "--battery")
      o.battery = std::strtof(v().c_str(), nullptr);
    else if (a == "--falls-every")
      o.falls_every_s = std::strtod(v().c_str(), nullptr);
    else if (a == "--domain")
      domain = std::atoi(v().c_str());
    else if (a == "--garbage")
      o.garbage = true;
    else if (a == "--nan")
      o.nan = true;
    else if (a == "--perception")
      o.perception = true;
    else if (a == "--game")
      o.game = true;
    else if (a == "--restarts")
      o.launcher = true, o.restarts = static_cast<uint32_t>(std::atoi(v().c_str()));
    else if (a == "--restarts-window")
      o.launcher = true, o.restarts_window = static_cast<uint32_t>(std::atoi(v().c_str()));
    else if (a == "--not-ready") {
      const std::string nr = v();
      const auto colon = nr.find(':');
      if (colon == std::string::npos) {
        std::cerr << "naostack-sim-robots: --not-ready NAME:STATE, got " << nr << "\n";
        return 2;
      }
      o.launcher = true;
      o.not_ready.emplace_back(nr.substr(0, colon), process_state(nr.substr(colon + 1)));
    } else {
      std::cerr << "naostack-sim-robots: unknown argument " << a << "\n";
      return 2;
    }
  }
  for (int i = 0; i < count; ++i) o.robots.push_back(prefix + std::to_string(i + 1));
  if (o.robots.empty()) {
    std::cerr << "naostack-sim-robots: no robots (--robot NAME or --count N)\n";
    return 2;
  }
  runtime::Host::block_signals();
  // Several participants in one process: Fast DDS 2.9's intra-process delivery deadlocks their
  // liveliness (WLP) threads against each other (seen here: writer deletion hung for minutes).
  // Real robots are one participant per process, so the simulated ones talk over the transports.
  eprosima::fastrtps::LibrarySettingsAttributes lib;
  lib.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(lib);
  try {
    struct Robot {
      std::unique_ptr<runtime::Participant> participant;
      std::unique_ptr<runtime::Params> params;
      std::unique_ptr<runtime::NodeContext> ctx;
      std::unique_ptr<SimRobot> node;
    };
    std::vector<Robot> robots;
    for (size_t i = 0; i < o.robots.size(); ++i) {
      Robot r;
      runtime::ParticipantOptions po;
      po.robot = o.robots[i];
      po.domain = domain;
      po.name = "sim-robot";
      r.participant = std::make_unique<runtime::Participant>(po);
      r.params = std::make_unique<runtime::Params>(runtime::Params::from_string("", "sim-robots"));
      r.ctx =
          std::make_unique<runtime::NodeContext>(runtime::NodeContext{*r.participant, *r.params, "sim_robot", false});
      r.node = std::make_unique<SimRobot>(*r.ctx, o, static_cast<int>(i));
      robots.push_back(std::move(r));
    }
    std::cout << "ready" << std::endl;
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    int sig = 0;
    sigwait(&set, &sig);
    for (auto it = robots.rbegin(); it != robots.rend(); ++it) it->node->shutdown();
  } catch (const std::exception& e) {
    std::cerr << "naostack-sim-robots: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
