// bench_e2e (issue 20): the robot side of the stack against the simulator, end to end. The
// processes of config/stacks/sim.yaml without the monitor (sim, hal_nao, field_color,
// perception, obstacles, logger, health, gamecontroller) started by `naostack run` with a
// generated stack file, on a DDS domain and a LoLA socket and log folder of their own; this
// binary listens on the robot's topics as any other reader would.
//   Stack        one run of the stack: after all are ready and a warm-up, for --e2e_seconds:
//                 image_to_field_boundary   camera image stamp -> nao/field_boundary here (its
//                                           image_stamp_ns names the image)
//                 image_to_visual_obstacles camera image stamp -> nao/visual_obstacles (image_stamp_ns)
//                 image_to_obstacle_model   camera image stamp -> the first nao/obstacle_model in
//                                           which a track's last_seen_ns is that stamp
//                 lola_to_obstacle_model    LoLA frame stamp (nao/sensors header, hal_nao's receive
//                                           time) -> the first nao/obstacle_model with a track
//                                           last seen at that stamp (the sonar path)
//                 lola_to_us_obstacles      nao/sensors stamp -> nao/us_obstacles (its header stamp
//                                           is the sensor frame's)
//                 lola_to_sensors           nao/sensors stamp -> nao/sensors here (hal_nao's hop)
//                 image_to_camera_topic     image stamp -> nao/camera/upper|lower here: the
//                                           simulator's rendering and one image hop, in every
//                                           image latency above
//                 camera_topic_to_<output>  per image: its arrival here -> the output's arrival
//                                           here (perception's own part of the three above)
//                each as <name>_p50_us, <name>_p99_us, <name>_n (pairs measured); cpu_pct_<process>:
//                user + system time of each process over the window (/proc/<pid>/stat), 100 = one
//                core; cpu_pct_robot: all but the simulator (launcher included), cpu_pct_issue_set:
//                hal_nao, perception, obstacles, logger, health, gamecontroller (the processes of
//                issue 20's hand measurement, 17.5 %); field_boundary_per_s (both cameras),
//                cpu_pct_bench_reader (this binary, its readers: on the same cores), loadavg_1m at
//                the start.
//   Baseline     the transport alone: a 614,400-byte nao::CameraImage on the image profile, as
//                the simulator writes it, from this process to a child process at 60 Hz for
//                --e2e_baseline_seconds: write stamp -> taken by the reader (p50_us, p99_us, n).
//                Stack adds image_to_field_boundary_over_transport_p50 when both ran.
// Obstacle model: it publishes on its own 12 ms timer and carries no input stamp in its header
// (its header stamp is its clock at publication). A track's last_seen_ns is the stamp of the
// newest measurement it took (a max): a sonar stamp newer than an image's hides that image, so
// image_to_obstacle_model measures only the images that were a track's newest input (the _n
// says how many). empty_field (sim.yaml's scenario) has no robot near enough for the sonar: no
// LoLA pairs there, hence close_obstacles by default.
//   bench_e2e [--e2e_seconds=S (25)] [--e2e_warmup_seconds=W (5)] [--e2e_scenario=NAME
//             (close_obstacles)] [--e2e_baseline_seconds=B (5)] [google benchmark flags]
// Environment: NAOSTACK_DOMAIN (default 47), NAOSTACK_CONFIG_DIR, FASTRTPS_DEFAULT_PROFILES_FILE
// (default <config>/qos/naostack.xml).
#include <benchmark/benchmark.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "services/runtime/node.hpp"
#include "services/runtime/params.hpp"
#include "test/support/process.hpp"

using namespace naostack;
namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;

namespace {

double g_seconds = 25.0;
double g_warmup_s = 5.0;
double g_baseline_s = 5.0;
std::string g_scenario = "close_obstacles";
double g_baseline_p50_us = 0;  // set by Baseline when it ran

constexpr const char* kRobot = "e2e";
// The baseline's image: its own topic, the cameras' type and profile.
constexpr topics::Topic<nao::CameraImage> kBaselineImage{"bench/e2e_image", "nao::CameraImage", "image",
                                                         "bench_e2e baseline image"};

int domain()
{
  const char* d = std::getenv("NAOSTACK_DOMAIN");
  return d && *d ? std::atoi(d) : 47;
}

fs::path bin_dir()
{
  return fs::read_symlink("/proc/self/exe").parent_path();
}

runtime::ParticipantOptions options(const std::string& robot, const char* name)
{
  runtime::ParticipantOptions o;
  o.domain = domain();
  o.robot = robot;
  o.name = name;
  return o;
}

// Latencies of one path, in microseconds.
struct Latencies {
  std::vector<double> us;
  void add(uint64_t from_ns, uint64_t to_ns)
  {
    if (from_ns && to_ns >= from_ns) us.push_back(static_cast<double>(to_ns - from_ns) / 1e3);
  }
  double percentile(double q)
  {
    if (us.empty()) return 0;
    std::sort(us.begin(), us.end());
    return us[static_cast<size_t>(q * static_cast<double>(us.size() - 1))];
  }
  void report(benchmark::State& state, const std::string& name)
  {
    state.counters[name + "_p50_us"] = percentile(0.50);
    state.counters[name + "_p99_us"] = percentile(0.99);
    state.counters[name + "_n"] = static_cast<double>(us.size());
  }
};

double load_average_1m()
{
  std::ifstream f("/proc/loadavg");
  double l = 0;
  f >> l;
  return l;
}

// ---- Baseline: one image hop between two processes -------------------------------------------
// The child: takes the images and prints "latency_ns N" per image, "ready" once its reader is up.
int run_baseline_child()
{
  runtime::Participant p(options("e2e-baseline", "bench_e2e_child"));
  runtime::TopicCounter counter;
  std::mutex mu;
  runtime::Subscription<nao::CameraImage> sub(
      p, kBaselineImage, "", counter, mu,
      [](const nao::CameraImage& img, const fdds::SampleInfo&) {
        const uint64_t now = runtime::now_ns();
        std::printf("latency_ns %llu\n", static_cast<unsigned long long>(now - img.header().stamp_ns()));
        std::fflush(stdout);
      },
      "");
  std::printf("ready\n");
  std::fflush(stdout);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  int sig = 0;
  sigwait(&set, &sig);
  return 0;
}

void BM_Baseline(benchmark::State& state)
{
  for (auto _ : state) {
    test::Process child({fs::read_symlink("/proc/self/exe").string(), "--baseline-child"},
                        {{"NAOSTACK_DOMAIN", std::to_string(domain())}});
    if (child.wait_for("ready", std::chrono::seconds(20)) < 0) {
      state.SkipWithError("the baseline child did not start");
      break;
    }
    runtime::Participant p(options("e2e-baseline", "bench_e2e"));
    runtime::TopicCounter counter;
    runtime::Publication<nao::CameraImage> pub(p, kBaselineImage, "", counter);
    if (!test::wait_until([&] { return pub.matched() > 0; }, std::chrono::seconds(20))) {
      state.SkipWithError("the baseline child's reader never matched");
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the reader side matched too
    auto img = std::make_unique<nao::CameraImage>();
    img->width(640);
    img->height(480);
    std::fill(img->data().begin(), img->data().end(), uint8_t{0x80});
    const auto period = std::chrono::microseconds(16667);  // both cameras' rate: 2 x 30 Hz
    const auto n = static_cast<int>(g_baseline_s / 0.016667);
    auto next = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      std::this_thread::sleep_until(next);
      next += period;
      img->header().stamp_ns(runtime::now_ns());
      pub.publish(*img);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last one arrives
    child.stop();
    Latencies l;
    std::istringstream out(child.out());
    std::string line;
    while (std::getline(out, line)) {
      if (line.rfind("latency_ns ", 0) == 0) l.us.push_back(std::stod(line.substr(11)) / 1e3);
    }
    state.counters["p50_us"] = l.percentile(0.50);
    state.counters["p99_us"] = l.percentile(0.99);
    state.counters["n"] = static_cast<double>(l.us.size());
    state.counters["missed"] = static_cast<double>(n) - static_cast<double>(l.us.size());
    g_baseline_p50_us = l.percentile(0.50);
  }
}

// ---- Stack: the robot side against the simulator ---------------------------------------------
void write_file(const fs::path& p, const std::string& text)
{
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("bench_e2e: cannot write " + p.string());
}

// config/stacks/sim.yaml's processes without the monitor, each with the run's overlay (its own
// LoLA socket, log folder and scenario), so a stack already running on this machine is not touched.
std::string stack_yaml(const fs::path& overlay)
{
  const std::string ov = "\"" + overlay.string() + "\"";
  std::ostringstream y;
  y << "stack: bench-e2e\nrobot: " << kRobot << "\nprofile: loopback\nready_timeout_s: 30.0\n"
    << "restart: {initial_backoff_s: 0.1, backoff_factor: 2.0, max_backoff_s: 5.0, max_restarts: 5, window_s: 60.0, "
       "reset_after_s: 30.0}\n"
    << "processes:\n"
    << "  - {name: sim, exec: naostack-sim, args: [\"--overlay\", " << ov
    << "], services: [sim], hold_stop_signals: true}\n"
    << "  - {name: hal_nao, nodes: [hal_nao], overlays: [" << ov << "]}\n"
    << "  - {name: field_color, nodes: [field_color], overlays: [" << ov << "]}\n"
    << "  - {name: perception, nodes: [field_boundary, visual_obstacles], overlays: [" << ov << "]}\n"
    << "  - {name: obstacles, nodes: [us_obstacles, obstacle_model], overlays: [" << ov << "]}\n"
    << "  - {name: logger, nodes: [logger], nice: 10, stop_timeout_s: 10.0, overlays: [" << ov << "]}\n"
    << "  - {name: health, nodes: [health], overlays: [" << ov << "]}\n"
    << "  - {name: gamecontroller, nodes: [identity, gamecontroller, team_comm], overlays: "
       "[\"stacks/sim-identity\", "
    << ov << "]}\n";
  return y.str();
}

// What arrives, under the subscriptions' common lock.
struct Observed {
  bool recording = false;
  std::optional<nao::LauncherStatus> launcher;
  Latencies image, fb, vo, om_image, om_lola, us, sensors;
  Latencies fb_after_image, vo_after_image, om_after_image;  // from the image's arrival here
  std::unordered_map<uint64_t, uint64_t> image_arrival;      // image stamp -> arrival here
  std::unordered_set<uint64_t> image_stamps, sensor_stamps, counted;
  std::unordered_map<uint32_t, uint64_t> last_seen;  // track id -> last_seen_ns in the previous model
  uint64_t om_unpaired = 0;                          // a new last_seen_ns that is neither
  // An output that names its image (image_stamp_ns), arrived now.
  void output_of_image(Latencies& from_stamp, Latencies& from_arrival, uint64_t image_stamp_ns)
  {
    image_stamps.insert(image_stamp_ns);  // also an image this binary's camera readers missed
    if (!recording) return;
    const uint64_t now = runtime::now_ns();
    from_stamp.add(image_stamp_ns, now);
    after_image(from_arrival, image_stamp_ns, now);
  }
  void after_image(Latencies& l, uint64_t image_stamp_ns, uint64_t now)
  {
    const auto it = image_arrival.find(image_stamp_ns);
    // Signed: the output may arrive here before this reader had taken the image.
    if (it != image_arrival.end()) l.us.push_back(static_cast<double>(static_cast<int64_t>(now - it->second)) / 1e3);
  }
};

std::map<std::string, pid_t> pids(const nao::LauncherStatus& s)
{
  std::map<std::string, pid_t> m;
  for (const auto& p : s.processes()) m[p.name().to_string()] = static_cast<pid_t>(p.pid());
  return m;
}

void BM_Stack(benchmark::State& state)
{
  for (auto _ : state) {
    state.counters["loadavg_1m"] = load_average_1m();
    test::TempDir work("naostack-bench-e2e");
    const fs::path ov = work.path() / "overlay";
    fs::create_directories(ov);
    const std::string sock = (work.path() / "lola").string();
    write_file(ov / "sim.yaml", "scenario: " + g_scenario + "\nlola:\n  socket: " + sock + "\n");
    write_file(ov / "hal_nao.yaml", "socket_path: " + sock + "\n");
    write_file(ov / "logger.yaml", "directory: " + (work.path() / "logs").string() + "\n");
    write_file(work.path() / "stack.yaml", stack_yaml(ov));

    runtime::Participant part(options(kRobot, "bench_e2e"));
    std::mutex mu;
    Observed o;
    runtime::TopicCounter c[8];
    using Info = fdds::SampleInfo;
    runtime::Subscription<nao::LauncherStatus> s_launcher(
        part, topics::launcher_status, "", c[0], mu, [&](const nao::LauncherStatus& s, const Info&) { o.launcher = s; },
        "");
    // The cameras' images themselves: their stamps (to pair the obstacle model's) and when they
    // arrive here (rendering plus one image hop: the part of every image latency that is not
    // perception's).
    auto on_image = [&](const nao::CameraImage& img, const Info&) {
      o.image_stamps.insert(img.header().stamp_ns());
      if (!o.recording) return;
      const uint64_t now = runtime::now_ns();
      o.image.add(img.header().stamp_ns(), now);
      o.image_arrival[img.header().stamp_ns()] = now;
    };
    runtime::Subscription<nao::CameraImage> s_upper(part, topics::camera_upper, "", c[1], mu, on_image, "");
    runtime::Subscription<nao::CameraImage> s_lower(part, topics::camera_lower, "", c[7], mu, on_image, "");
    runtime::Subscription<nao::SensorFrame> s_sensors(
        part, topics::sensors, "", c[2], mu,
        [&](const nao::SensorFrame& f, const Info&) {
          o.sensor_stamps.insert(f.header().stamp_ns());
          if (o.recording) o.sensors.add(f.header().stamp_ns(), runtime::now_ns());
        },
        "");
    runtime::Subscription<nao::FieldBoundary> s_fb(
        part, topics::field_boundary, "", c[3], mu,
        [&](const nao::FieldBoundary& b, const Info&) {
          o.output_of_image(o.fb, o.fb_after_image, b.image_stamp_ns());
        },
        "");
    runtime::Subscription<nao::VisualObstacles> s_vo(
        part, topics::visual_obstacles, "", c[4], mu,
        [&](const nao::VisualObstacles& v, const Info&) {
          o.output_of_image(o.vo, o.vo_after_image, v.image_stamp_ns());
        },
        "");
    runtime::Subscription<nao::UsObstacles> s_us(
        part, topics::us_obstacles, "", c[5], mu,
        [&](const nao::UsObstacles& u, const Info&) {
          o.sensor_stamps.insert(u.header().stamp_ns());  // also a frame the nao/sensors reader missed
          if (o.recording) o.us.add(u.header().stamp_ns(), runtime::now_ns());
        },
        "");
    runtime::Subscription<nao::ObstacleModel> s_om(
        part, topics::obstacle_model, "", c[6], mu,
        [&](const nao::ObstacleModel& m, const Info&) {
          const uint64_t now = runtime::now_ns();
          for (const auto& t : m.obstacles()) {
            uint64_t& prev = o.last_seen[t.id()];
            const uint64_t seen = t.last_seen_ns();
            if (seen == prev) continue;
            prev = seen;
            // The first model that carries this stamp, once per stamp (one image may update
            // several tracks).
            if (!o.recording || !o.counted.insert(seen).second) continue;
            if (o.image_stamps.count(seen)) {
              o.om_image.add(seen, now);
              o.after_image(o.om_after_image, seen, now);
            } else if (o.sensor_stamps.count(seen))
              o.om_lola.add(seen, now);
            else
              ++o.om_unpaired;
          }
        },
        "");

    test::Process launcher({(bin_dir() / "naostack").string(), "run", (work.path() / "stack.yaml").string(), "--robot",
                            kRobot, "--domain", std::to_string(domain()), "--config-dir",
                            runtime::config_dir().string(), "--bin-dir", bin_dir().string()},
                           {}, test::Stdio{.merge_stderr = true});
    auto launcher_status = [&] {
      std::lock_guard l(mu);
      return o.launcher;
    };
    if (!test::wait_until(
            [&] {
              const auto s = launcher_status();
              return s && s->all_ready();
            },
            std::chrono::seconds(60))) {
      std::fprintf(stderr, "%s\n", launcher.out().c_str());
      state.SkipWithError("the stack was not all ready within 60 s (its output above)");
      break;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(g_warmup_s));

    const auto before = pids(*launcher_status());
    std::map<std::string, double> cpu0;
    for (const auto& [name, pid] : before) cpu0[name] = test::cpu_seconds(pid);
    cpu0["launcher"] = test::cpu_seconds(launcher.pid());
    const double self0 = test::cpu_seconds(getpid());
    const uint64_t t0 = runtime::now_ns();
    {
      std::lock_guard l(mu);
      o.recording = true;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(g_seconds));
    std::map<std::string, double> cpu1;
    for (const auto& [name, pid] : before) cpu1[name] = test::cpu_seconds(pid);
    cpu1["launcher"] = test::cpu_seconds(launcher.pid());
    const double self1 = test::cpu_seconds(getpid());
    const double wall_s = static_cast<double>(runtime::now_ns() - t0) / 1e9;
    {
      std::lock_guard l(mu);
      o.recording = false;
    }
    // A process restarted within the window: its CPU time and the latencies are not one run's.
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // a launcher status from after the window
    const auto after = pids(*launcher_status());
    std::string restarted;
    for (const auto& [name, pid] : before) {
      const auto now = after.find(name);
      if (now == after.end() || now->second != pid || cpu1[name] < 0) restarted += " " + name;
    }
    const int stop_code = launcher.stop(std::chrono::seconds(20));
    state.counters["stack_stop_exit"] = stop_code;
    if (!restarted.empty()) {
      state.SkipWithError(("restarted during the measurement:" + restarted).c_str());
      break;
    }

    std::lock_guard l(mu);
    o.fb.report(state, "image_to_field_boundary");
    o.vo.report(state, "image_to_visual_obstacles");
    o.om_image.report(state, "image_to_obstacle_model");
    o.om_lola.report(state, "lola_to_obstacle_model");
    o.us.report(state, "lola_to_us_obstacles");
    o.sensors.report(state, "lola_to_sensors");
    o.image.report(state, "image_to_camera_topic");
    o.fb_after_image.report(state, "camera_topic_to_field_boundary");
    o.vo_after_image.report(state, "camera_topic_to_visual_obstacles");
    o.om_after_image.report(state, "camera_topic_to_obstacle_model");
    state.counters["obstacle_model_unpaired_n"] = static_cast<double>(o.om_unpaired);
    state.counters["field_boundary_per_s"] = static_cast<double>(o.fb.us.size()) / wall_s;
    state.counters["window_s"] = wall_s;
    if (g_baseline_p50_us > 0) {
      state.counters["image_to_field_boundary_over_transport_p50"] = o.fb.percentile(0.5) / g_baseline_p50_us;
    }
    static const std::set<std::string> issue_set = {"hal_nao", "perception", "obstacles",
                                                    "logger",  "health",     "gamecontroller"};
    double robot = 0, issue = 0;
    for (const auto& [name, t0s] : cpu0) {
      const double pct = 100.0 * (cpu1[name] - t0s) / wall_s;
      state.counters["cpu_pct_" + name] = pct;
      if (name != "sim") robot += pct;
      if (issue_set.count(name)) issue += pct;
    }
    state.counters["cpu_pct_robot"] = robot;
    // This binary's readers (both camera images copied out at 60 Hz): on the same two cores.
    state.counters["cpu_pct_bench_reader"] = 100.0 * (self1 - self0) / wall_s;
    state.counters["cpu_pct_issue_set"] = issue;
  }
}

}  // namespace

int main(int argc, char** argv)
{
  if (argc == 2 && std::strcmp(argv[1], "--baseline-child") == 0) {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    return run_baseline_child();
  }
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--e2e_seconds=", 14) == 0) {
      g_seconds = std::atof(argv[i] + 14);
    } else if (std::strncmp(argv[i], "--e2e_warmup_seconds=", 21) == 0) {
      g_warmup_s = std::atof(argv[i] + 21);
    } else if (std::strncmp(argv[i], "--e2e_baseline_seconds=", 23) == 0) {
      g_baseline_s = std::atof(argv[i] + 23);
    } else if (std::strncmp(argv[i], "--e2e_scenario=", 15) == 0) {
      g_scenario = argv[i] + 15;
    } else {
      args.push_back(argv[i]);
    }
  }
  // The children find the loopback profile as every tool does (DESIGN.md §7).
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", (runtime::config_dir() / "qos" / "naostack.xml").c_str(), 0);
  benchmark::RegisterBenchmark("Baseline/image_transport", BM_Baseline)->Iterations(1)->Unit(benchmark::kSecond);
  benchmark::RegisterBenchmark("Stack", BM_Stack)->Iterations(1)->Unit(benchmark::kSecond);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
