// bench_hal (issue 3): decode time per frame; against the LoLA simulator over a real Unix
// socket with real Fast DDS: frame-in -> nao/sensors-published latency, reply latency (as
// hal_nao and as LoLA see it), missed replies; the cycle with 0, 1 and 5 readers of
// nao/sensors (readers:1 is the figure, readers:0 the baseline with nobody to wake).
//   bench_hal [--hal_seconds=N] [--machine_seconds=M] [--sim_priority=P] [--hal_cpu=C]
//             [--sim_cpu=C] [google benchmark flags]
//   N: cycle run length per reader count (default 60 s); M: length of the machine's own scheduling baseline
//   (default 20 s); P: simulator thread SCHED_FIFO priority (default 60); C: CPU to pin hal's
//   cycle thread / the simulator thread to, -1: any. Default: both on the last CPU this process
//   may use. LoLA and hal_nao strictly alternate (a frame, then its reply), so on one CPU each
//   wakes the other without a cross-CPU wake-up; on this VM those took up to 14 ms (the machine
//   baseline below shows them), on one CPU LoLA's view of the reply stays under 150 us.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>

#include <msgpack.hpp>
#include <sched.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "hal_nao/lola_codec.hpp"
#include "hal_nao/node.hpp"
#include "services/runtime/params.hpp"
#include "services/common/realtime/realtime.hpp"
#include "sim/lola/lola_simulator.hpp"
#include "test/support/dds.hpp"  // header-only parts: intra_process_delivery

using namespace naostack;

namespace {

double g_seconds = 60.0;
double g_machine_seconds = 20.0;
int g_sim_priority = 60;
int g_hal_cpu = -2;  // -2: the default above
int g_sim_cpu = -2;

// A real frame: what the simulator sends, taken off its socket once.
std::vector<uint8_t> simulator_frame()
{
  static std::vector<uint8_t> frame = [] {
    char tmpl[] = "/tmp/bench_hal_XXXXXX";
    const std::filesystem::path dir = mkdtemp(tmpl);
    lola_sim::LolaSimOptions o;
    o.socket_path = (dir / "robocup").string();
    o.noise = 1.0;
    lola_sim::LolaSimulator sim(o);
    sim.start();
    // Capture with a raw socket client.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, o.socket_path.c_str(), sizeof(a.sun_path) - 1);
    ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
    std::vector<uint8_t> b(lola::kSensorFrameBytes);
    ::recv(fd, b.data(), b.size(), MSG_WAITALL);
    ::close(fd);
    sim.stop();
    std::filesystem::remove_all(dir);
    return b;
  }();
  return frame;
}

void BM_Decode(benchmark::State& state)
{
  const auto frame = simulator_frame();
  lola::SensorDecoder d;
  lola::SensorFrame f;
  for (auto _ : state) {
    const auto r = d.decode(frame.data(), frame.size(), f);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(f);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * frame.size()));
  if (d.counters().total_errors() != 0) state.SkipWithError("decode failed");
}
BENCHMARK(BM_Decode);

// Baseline: plain msgpack::unpack into an object_handle (a fresh zone and parser per frame),
// the way most clients read LoLA; no field extraction.
void BM_Decode_MsgpackUnpackBaseline(benchmark::State& state)
{
  const auto frame = simulator_frame();
  for (auto _ : state) {
    auto oh = msgpack::unpack(reinterpret_cast<const char*>(frame.data()), frame.size());
    benchmark::DoNotOptimize(oh.get());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * frame.size()));
}
BENCHMARK(BM_Decode_MsgpackUnpackBaseline);

void BM_EncodeActuators(benchmark::State& state)
{
  lola::ActuatorCommand c;
  c.stiffness.fill(0.5f);
  std::array<uint8_t, lola::kMaxActuatorBytes> buf{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(lola::encode_actuators(c, lola::kAllActuators, buf.data(), buf.size()));
  }
}
BENCHMARK(BM_EncodeActuators);

// nao/sensors publish alone (sensors profile, one reader on another participant): the DDS
// share of frame-in -> published, with warm caches (back-to-back writes).
void BM_PublishSensorFrame(benchmark::State& state)
{
  // Back to back, a second participant of this process would be lapped by the writer; with
  // data-sharing between participants of one process Fast DDS 2.9 then crashes in the reader's
  // DataSharingListener (seen here; not across processes, which naostack-topic pub/echo at
  // 10 kHz showed). Intra-process delivery keeps that out of this figure.
  test::intra_process_delivery(true);
  runtime::ParticipantOptions po;
  po.name = "bench_hal_pub";
  runtime::Participant writer_p(po);
  runtime::Participant reader_p(po);
  std::atomic<uint64_t> received{0};
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    std::atomic<uint64_t>* n;
    nao::SensorFrame s;
    void on_data_available(eprosima::fastdds::dds::DataReader* r) override
    {
      eprosima::fastdds::dds::SampleInfo info;
      while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) ++*n;
    }
  } listener;
  listener.n = &received;
  auto* reader =
      reader_p.create_reader(topics::sensors.name, topics::sensors.type_name, topics::sensors.profile, &listener);
  auto* writer = writer_p.create_writer(topics::sensors.name, topics::sensors.type_name, topics::sensors.profile);
  for (int i = 0; i < 300; ++i) {
    eprosima::fastdds::dds::PublicationMatchedStatus m;
    writer->get_publication_matched_status(m);
    if (m.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  nao::SensorFrame f;
  uint32_t seq = 0;
  for (auto _ : state) {
    f.header().seq(++seq);
    writer->write(&f);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  state.counters["received"] = static_cast<double>(received.load());
  // The reader goes first: with data-sharing in one process, deleting the writer unmaps the pool
  // the reader's listener thread may still be reading (Fast DDS 2.9 crashed here that way).
  reader_p.destroy(reader);
  writer_p.destroy(writer);
}
BENCHMARK(BM_PublishSensorFrame)->UseRealTime();

// The whole cycle for g_seconds: LoLA simulator thread <-> hal_nao node (its cycle thread at
// the configured SCHED_FIFO priority) -> Fast DDS -> readers on participants of their own
// (the benchmark's argument: how many).
void BM_CycleAgainstSimulator(benchmark::State& state)
{
  char tmpl[] = "/tmp/bench_hal_XXXXXX";
  const std::filesystem::path dir = mkdtemp(tmpl);
  const std::string socket = (dir / "robocup").string();
  std::ofstream(dir / "hal_nao.yaml") << "socket_path: " << socket << "\ncycle_cpu: " << g_hal_cpu << "\n";

  // hal_nao runs in a process of its own (config/stacks), so its readers are in other processes.
  // With Fast DDS's intra-process delivery the bench's reader callback would run inside hal's
  // write() on the cycle thread, which never happens on the robot: the transports carry it here.
  test::intra_process_delivery(false);

  lola_sim::LolaSimOptions so;
  so.socket_path = socket;
  so.obstacles = {{0.8, 0.1, 0.1}};
  so.noise = 1.0;
  // Real-time like LoLA, and above hal_nao's cycle (50) as LoLA is on the robot. (Below it, at
  // 40, the figures were worse, not better: 08:41 run, docs/benchmarks.md.)
  so.realtime_priority = g_sim_priority;
  so.cpu = g_sim_cpu;
  lola_sim::LolaSimulator sim(so);
  sim.start();

  runtime::ParticipantOptions po;
  po.name = "bench_hal";
  runtime::Participant hal_participant(po);
  auto params = runtime::Params::load(runtime::config_dir() / "hal_nao.yaml", {dir / "hal_nao.yaml"});
  runtime::NodeContext hal_ctx{hal_participant, params, "hal_nao", false};

  // Each reader on a participant of its own (on the robot two of them share a process); every one
  // of them is woken by hal's write().
  struct Reader : runtime::Node {
    std::atomic<uint64_t> received{0};
    explicit Reader(runtime::NodeContext& c) : Node(c)
    {
      subscribe(topics::sensors, [this](const nao::SensorFrame&) { ++received; });
    }
  };
  struct ReaderProcess {
    runtime::Participant participant;
    runtime::Params params;
    runtime::NodeContext ctx;
    Reader reader;
    explicit ReaderProcess(const runtime::ParticipantOptions& o)
        : participant(o), ctx{participant, params, "bench_reader", false}, reader(ctx)
    {}
  };
  const auto readers = static_cast<size_t>(state.range(0));
  std::vector<std::unique_ptr<ReaderProcess>> reader_processes;
  for (size_t i = 0; i < readers; ++i) reader_processes.push_back(std::make_unique<ReaderProcess>(po));
  auto received = [&] {
    uint64_t n = 0;
    for (const auto& r : reader_processes) n += r->reader.received;
    return n;
  };

  for (auto _ : state) {
    hal_nao::HalNode hal(hal_ctx);
    // Warm up (discovery, first frames) until every reader has had frames, then measure from zero.
    std::this_thread::sleep_for(std::chrono::seconds(2));
    auto all_receiving = [&] {
      for (const auto& r : reader_processes)
        if (r->reader.received == 0) return false;
      return true;
    };
    for (int i = 0; i < 100 && !all_receiving(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (!all_receiving()) state.SkipWithError("a reader of nao/sensors never received a frame");
    hal.bridge().reply_latency().reset();
    hal.bridge().publish_latency().reset();
    sim.reset_latency();
    const auto s0 = sim.stats();
    const auto h0 = hal.bridge().stats();
    const uint64_t r0 = received();
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::duration<double>(g_seconds));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto s1 = sim.stats();
    const auto h1 = hal.bridge().stats();
    const auto lola_reply = sim.reply_latency();
    const uint64_t r1 = received();
    // The reader goes before the writer: with data-sharing between participants of one process,
    // deleting the writer frees the pool the reader's listener may still read (see above).
    for (auto& r : reader_processes) r->reader.shutdown();
    hal.shutdown();

    state.counters["seconds"] = elapsed;
    state.counters["frames"] = static_cast<double>(s1.frames_sent - s0.frames_sent);
    state.counters["missed"] = static_cast<double>(s1.missed_replies - s0.missed_replies);
    state.counters["hal_missed"] = static_cast<double>(h1.missed_replies - h0.missed_replies);
    state.counters["lost_frames"] = static_cast<double>(h1.lost_frames - h0.lost_frames);
    state.counters["decode_errors"] = static_cast<double>(h1.decode_errors - h0.decode_errors);
    state.counters["late_frames"] = static_cast<double>(s1.late_frames - s0.late_frames);
    state.counters["published_p50_us"] = h1.publish_latency_p50_us;
    state.counters["published_p99_us"] = h1.publish_latency_p99_us;
    state.counters["published_max_us"] = h1.publish_latency_max_us;
    state.counters["reply_p50_us"] = h1.reply_latency_p50_us;
    state.counters["reply_p99_us"] = h1.reply_latency_p99_us;
    state.counters["reply_max_us"] = h1.reply_latency_max_us;
    state.counters["lola_reply_p50_us"] = lola_reply.p50_us;
    state.counters["lola_reply_p99_us"] = lola_reply.p99_us;
    state.counters["lola_reply_max_us"] = lola_reply.max_us;
    // Per reader: each should see every frame, 83.3 Hz.
    state.counters["received_hz"] =
        readers == 0 ? 0.0 : static_cast<double>(r1 - r0) / elapsed / static_cast<double>(readers);
    state.counters["readers"] = static_cast<double>(readers);
    state.counters["realtime"] = h1.realtime ? 1 : 0;
    state.counters["mlocked"] = h1.memory_locked ? 1 : 0;
    state.counters["hal_cpu"] = g_hal_cpu;  // requested; a refused pin is a warning on stderr
    state.counters["sim_cpu"] = g_sim_cpu;
  }
  sim.stop();
  std::filesystem::remove_all(dir);
}
// readers: 1 is the figure; 0 is hal's own work and a write with nobody to wake (the
// baseline); 5 is the robot stack's count (config/stacks/robot.yaml: camera, us_obstacles,
// obstacle_model, logger, health, in four processes; data-sharing wakes each reader on its own).
BENCHMARK(BM_CycleAgainstSimulator)
    ->ArgName("readers")
    ->Arg(1)
    ->Arg(0)
    ->Arg(5)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// The machine's own baseline (what cyclictest measures): a thread at hal's cycle priority, on
// hal's CPU, mlocked, sleeps to the next 12 ms deadline and then works for 100 us, for
// g_machine_seconds. Wake-up latency (deadline -> running) and stalls inside the work (a gap of
// over 100 us between two clock reads of a busy loop) are what any cycle on this machine is
// subject to; hal's own latencies can be read against them from the same run.
void BM_MachineSchedulingBaseline(benchmark::State& state)
{
  for (auto _ : state) {
    lola::LatencyHistogram wake;
    uint64_t stalls_over_100us = 0;
    uint64_t wakes_over_1ms = 0;
    uint64_t worst_stall_ns = 0;
    uint64_t cycles = 0;
    bool realtime = false, pinned = false;
    const bool mlocked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    std::thread t([&] {
      realtime = naostack::realtime::set_fifo(50).empty();
      pinned = g_hal_cpu >= 0 && naostack::realtime::pin_to_cpu(g_hal_cpu).empty();
      auto now = [] { return static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()); };
      const uint64_t end = now() + static_cast<uint64_t>(g_machine_seconds * 1e9);
      uint64_t next = now();
      while (next < end) {
        next += lola::kCyclePeriodNs;
        const timespec ts{static_cast<time_t>(next / 1000000000ull), static_cast<long>(next % 1000000000ull)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
        const uint64_t woke = now();
        wake.add(woke - next);
        if (woke - next > 1'000'000) ++wakes_over_1ms;
        uint64_t prev = woke;
        while (prev - woke < 100'000) {
          const uint64_t n = now();
          if (n - prev > 100'000) ++stalls_over_100us;
          worst_stall_ns = std::max(worst_stall_ns, n - prev);
          prev = n;
        }
        ++cycles;
      }
    });
    t.join();
    state.counters["cycles"] = static_cast<double>(cycles);
    state.counters["wake_p50_us"] = wake.percentile_us(0.5);
    state.counters["wake_p99_us"] = wake.percentile_us(0.99);
    state.counters["wake_max_us"] = wake.max_us();
    state.counters["wake_over_1ms"] = static_cast<double>(wakes_over_1ms);
    state.counters["stalls_over_100us"] = static_cast<double>(stalls_over_100us);
    state.counters["worst_stall_us"] = static_cast<double>(worst_stall_ns) / 1000.0;
    state.counters["realtime"] = realtime ? 1 : 0;
    state.counters["mlocked"] = mlocked ? 1 : 0;
    state.counters["cpu"] = pinned ? g_hal_cpu : -1;
  }
}
BENCHMARK(BM_MachineSchedulingBaseline)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv)
{
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--hal_seconds=", 14) == 0) {
      g_seconds = std::atof(argv[i] + 14);
    } else if (std::strncmp(argv[i], "--machine_seconds=", 18) == 0) {
      g_machine_seconds = std::atof(argv[i] + 18);
    } else if (std::strncmp(argv[i], "--hal_cpu=", 10) == 0) {
      g_hal_cpu = std::atoi(argv[i] + 10);
    } else if (std::strncmp(argv[i], "--sim_cpu=", 10) == 0) {
      g_sim_cpu = std::atoi(argv[i] + 10);
    } else if (std::strncmp(argv[i], "--sim_priority=", 15) == 0) {
      g_sim_priority = std::atoi(argv[i] + 15);
    } else {
      args.push_back(argv[i]);
    }
  }
  if (g_hal_cpu == -2 || g_sim_cpu == -2) {
    cpu_set_t set;
    CPU_ZERO(&set);
    int last = -1;
    if (sched_getaffinity(0, sizeof(set), &set) == 0) {
      for (int c = 0; c < CPU_SETSIZE; ++c) {
        if (CPU_ISSET(c, &set)) last = c;
      }
    }
    if (g_hal_cpu == -2) g_hal_cpu = last;
    if (g_sim_cpu == -2) g_sim_cpu = last;
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
