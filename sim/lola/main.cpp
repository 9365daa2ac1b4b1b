// naostack-lola-sim: a standalone LoLA simulator (see lola_simulator.hpp, README.md).
//   naostack-lola-sim [--socket PATH] [--obstacle x,y[,r]]... [--fault KIND@SECONDS[:ARG]]...
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "services/runtime/param_table.hpp"
#include "services/runtime/params.hpp"
#include "services/runtime/participant.hpp"
#include "sim/lola/lola_simulator.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int)
{
  g_stop = 1;
}

void usage(std::ostream& o)
{
  o << "usage: naostack-lola-sim [options]\n"
       "Serves a LoLA socket: one 896-byte sensor frame every 12 ms, one actuator reply per frame.\n\n"
       "options:\n"
       "  --socket PATH         socket path (default: socket_path of config/lola_sim.yaml)\n"
       "  --config-dir DIR      config folder (default $NAOSTACK_CONFIG_DIR)\n"
       "  --obstacle X,Y[,R]    obstacle for the sonar model, robot-relative metres (repeatable)\n"
       "  --battery-order O     charge,status,current,temperature | charge,current,status,temperature\n"
       "  --realtime-priority P SCHED_FIFO priority of the serving thread (default: config)\n"
       "  --cpu N               pin the serving thread to CPU N, -1: any (default: config)\n"
       "  --fault KIND@T[:ARG]  at T seconds after the first client: drop (close the client),\n"
       "                        stall:MS (no frames for MS ms), malformed:N, truncated:N (N frames)\n"
       "  --duration S          exit after S seconds\n"
       "  --state-file PATH     write joints, LEDs and counters as JSON every 100 ms (tests)\n"
       "  --help                this text\n";
}

struct Fault {
  std::string kind;
  double at_s = 0;
  double arg = 0;
  bool done = false;
};

Fault parse_fault(const std::string& text)
{
  Fault f;
  const auto at = text.find('@');
  if (at == std::string::npos) throw std::invalid_argument("--fault '" + text + "': expected KIND@SECONDS[:ARG]");
  f.kind = text.substr(0, at);
  std::string rest = text.substr(at + 1);
  const auto colon = rest.find(':');
  try {
    f.at_s = std::stod(rest.substr(0, colon));
    if (colon != std::string::npos) f.arg = std::stod(rest.substr(colon + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("--fault '" + text + "': expected KIND@SECONDS[:ARG] with numbers");
  }
  if (f.kind != "drop" && f.kind != "stall" && f.kind != "malformed" && f.kind != "truncated") {
    throw std::invalid_argument("--fault '" + text + "': unknown kind '" + f.kind +
                                "' (drop, stall, malformed, truncated)");
  }
  if (f.kind != "drop" && f.arg <= 0) throw std::invalid_argument("--fault '" + text + "': needs :ARG > 0");
  return f;
}

// config/lola_sim.yaml, declared once: key, limits, unit, meaning.
struct FileParams {
  std::string socket_path;
  double period_ms;
  lola::BatteryOrder battery_order;
  double sonar_max_m, battery_start, battery_drain_per_s, ambient_c, joint_response, heat_c_per_a2s, cool_per_s;
  double noise;
  int seed, cpu, realtime_priority;
};

const naostack::runtime::ParamTable<FileParams>& file_table()
{
  using naostack::runtime::at_least;
  using naostack::runtime::in;
  static const auto t =
      naostack::runtime::ParamTable<FileParams>()
          .text("socket_path", &FileParams::socket_path, {}, "LoLA's Unix socket (NAO V6: /tmp/robocup)", true)
          .number("period_ms", &FileParams::period_ms, in(1, 1000), "ms", "one sensor frame this often (LoLA: 12)")
          .choice("battery_order", &FileParams::battery_order, lola::battery_order_names(),
                  "wire order of the Battery values")
          .number("sonar_max_m", &FileParams::sonar_max_m, naostack::runtime::above(0), "m",
                  "what the sonar reports without an echo")
          .number("battery_start", &FileParams::battery_start, in(0, 1), "", "charge at start")
          .number("battery_drain_per_s", &FileParams::battery_drain_per_s, at_least(0), "1/s",
                  "charge fraction lost per second at rest")
          .number("ambient_c", &FileParams::ambient_c, in(-20, 80), "degC", "joint and battery start temperature")
          .number("joint_response", &FileParams::joint_response, in(0, 1), "",
                  "share of the position error a joint removes per cycle at stiffness 1")
          .number("heat_c_per_a2s", &FileParams::heat_c_per_a2s, at_least(0), "degC/(A^2 s)", "joint heating (I^2 R)")
          .number("cool_per_s", &FileParams::cool_per_s, at_least(0), "1/s", "Newton cooling towards ambient")
          .number("noise", &FileParams::noise, at_least(0), "", "sensor noise scale, 0: deterministic frames")
          .number("seed", &FileParams::seed, at_least(0), "", "noise seed")
          .number("cpu", &FileParams::cpu, at_least(-1), "", "pin the serving thread to this CPU, -1: any")
          .number("realtime_priority", &FileParams::realtime_priority, in(0, 99), "",
                  "SCHED_FIFO priority of the serving thread, 0: normal scheduling");
  return t;
}

// --battery-order: one of the names the config file takes.
lola::BatteryOrder parse_order(const std::string& s)
{
  std::string known;
  for (const auto& [name, order] : lola::battery_order_names()) {
    if (name == s) return order;
    known += (known.empty() ? "" : " or ") + name;
  }
  throw std::invalid_argument("--battery-order: battery order '" + s + "': expected " + known);
}

template <size_t N> void json_array(std::ostream& o, const char* name, const std::array<float, N>& a)
{
  o << "\"" << name << "\":[";
  for (size_t i = 0; i < N; ++i) o << (i ? "," : "") << a[i];
  o << "]";
}

void write_state(const std::string& path, const lola_sim::LolaSimulator& sim)
{
  const auto j = sim.joints();
  const auto a = sim.actuators();
  const auto s = sim.stats();
  const auto l = sim.reply_latency();
  std::ostringstream o;
  o << "{";
  json_array(o, "position_rad", j.position_rad);
  o << ",";
  json_array(o, "commanded_position_rad", j.commanded_position_rad);
  o << ",";
  json_array(o, "stiffness", j.stiffness);
  o << ",";
  json_array(o, "l_eye", a.l_eye);
  o << ",";
  json_array(o, "r_eye", a.r_eye);
  o << ",\"sonar_enable\":[" << a.sonar_enable[0] << "," << a.sonar_enable[1] << "]";
  o << ",\"client_connected\":" << (s.client_connected ? "true" : "false")
    << ",\"clients_accepted\":" << s.clients_accepted << ",\"frames_sent\":" << s.frames_sent
    << ",\"faulty_frames_sent\":" << s.faulty_frames_sent << ",\"replies\":" << s.replies
    << ",\"missed_replies\":" << s.missed_replies << ",\"late_frames\":" << s.late_frames
    << ",\"reply_errors\":" << s.reply_errors << ",\"reply_p50_us\":" << l.p50_us << ",\"reply_p99_us\":" << l.p99_us
    << "}\n";
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << o.str();
  }
  std::rename(tmp.c_str(), path.c_str());
}

}  // namespace

int main(int argc, char** argv)
{
  std::string socket_override, config_dir, state_file, order_override;
  std::vector<lola_sim::Obstacle> obstacles;
  std::vector<Fault> faults;
  double duration_s = 0;
  int priority_override = -1;
  int cpu_override = -2;  // -2: from config
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--help" || a == "-h") {
        usage(std::cout);
        return 0;
      } else if (a == "--socket") {
        socket_override = value();
      } else if (a == "--config-dir") {
        config_dir = value();
      } else if (a == "--obstacle") {
        obstacles.push_back(lola_sim::parse_obstacle(value()));
      } else if (a == "--battery-order") {
        order_override = value();
      } else if (a == "--cpu") {
        cpu_override = std::stoi(value());
        if (cpu_override < -1)
          throw std::invalid_argument("--cpu " + std::to_string(cpu_override) + ": expected a CPU number or -1");
      } else if (a == "--realtime-priority") {
        priority_override = std::stoi(value());
      } else if (a == "--fault") {
        faults.push_back(parse_fault(value()));
      } else if (a == "--duration") {
        duration_s = std::stod(value());
      } else if (a == "--state-file") {
        state_file = value();
      } else {
        throw std::invalid_argument("unknown option " + a);
      }
    }

    const std::filesystem::path dir = config_dir.empty() ? runtime::config_dir() : std::filesystem::path(config_dir);
    const auto params = runtime::Params::load(dir / "lola_sim.yaml");
    const FileParams f = file_table().read(params);
    params.check_all_used();
    lola_sim::LolaSimOptions opt;
    opt.socket_path = socket_override.empty() ? f.socket_path : socket_override;
    opt.period = std::chrono::nanoseconds(static_cast<int64_t>(f.period_ms * 1e6));
    opt.battery_order = order_override.empty() ? f.battery_order : parse_order(order_override);
    opt.sonar_max_m = f.sonar_max_m;
    opt.battery_start = f.battery_start;
    opt.battery_drain_per_s = f.battery_drain_per_s;
    opt.ambient_c = f.ambient_c;
    opt.joint_response = f.joint_response;
    opt.heat_c_per_a2s = f.heat_c_per_a2s;
    opt.cool_per_s = f.cool_per_s;
    opt.noise = f.noise;
    opt.seed = static_cast<uint32_t>(f.seed);
    opt.realtime_priority = priority_override >= 0 ? priority_override : f.realtime_priority;
    opt.cpu = cpu_override >= -1 ? cpu_override : f.cpu;
    opt.obstacles = obstacles;

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::signal(SIGPIPE, SIG_IGN);
    lola_sim::LolaSimulator sim(opt);
    sim.start();
    std::cerr << "naostack-lola-sim: serving " << opt.socket_path << " every "
              << static_cast<double>(opt.period.count()) * 1e-6 << " ms, " << obstacles.size() << " obstacle(s)\n";

    const auto t0 = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point first_client{};
    bool have_client = false;
    while (!g_stop) {
      std::this_thread::sleep_for(10ms);
      const auto now = std::chrono::steady_clock::now();
      if (duration_s > 0 && now - t0 >= std::chrono::duration<double>(duration_s)) break;
      if (!have_client && sim.stats().clients_accepted > 0) {
        have_client = true;
        first_client = now;
      }
      if (have_client) {
        const double t = std::chrono::duration<double>(now - first_client).count();
        for (auto& f : faults) {
          if (f.done || t < f.at_s) continue;
          f.done = true;
          std::cerr << "naostack-lola-sim: fault " << f.kind << " at " << t << " s\n";
          if (f.kind == "drop")
            sim.drop_client();
          else if (f.kind == "stall")
            sim.stall(std::chrono::nanoseconds(static_cast<int64_t>(f.arg * 1e6)));
          else if (f.kind == "malformed")
            sim.send_malformed(static_cast<int>(f.arg));
          else if (f.kind == "truncated")
            sim.send_truncated(static_cast<int>(f.arg));
        }
      }
      static auto last_state = now;
      if (!state_file.empty() && now - last_state >= 100ms) {
        last_state = now;
        write_state(state_file, sim);
      }
    }
    if (!state_file.empty()) write_state(state_file, sim);
    const auto s = sim.stats();
    const auto l = sim.reply_latency();
    sim.stop();
    std::fprintf(stderr,
                 "naostack-lola-sim: %llu frames, %llu faulty, %llu replies, %llu missed, %llu late, "
                 "reply p50 %.0f us p99 %.0f us\n",
                 static_cast<unsigned long long>(s.frames_sent), static_cast<unsigned long long>(s.faulty_frames_sent),
                 static_cast<unsigned long long>(s.replies), static_cast<unsigned long long>(s.missed_replies),
                 static_cast<unsigned long long>(s.late_frames), l.p50_us, l.p99_us);
  } catch (const std::exception& e) {
    std::cerr << "naostack-lola-sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
