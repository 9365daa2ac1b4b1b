// bench_transport: one-way latency between two processes on this machine, over the loopback
// participant profile (SHM + UDP on 127.0.0.1).
//   small_realtime      nao::Ping (100 bytes), realtime profile
//   image_copy          640x480 YUYV nao::CameraImage, image_copy profile: the baseline
//                       (no data-sharing: serialized through the SHM transport)
//   image_datasharing   the image profile: data-sharing, write() copies into the shared pool
//   image_loan          the image profile with loans: the writer fills a loaned sample in place,
//                       the reader reads it in place (zero copy)
// The parent writes a sample stamped with CLOCK_MONOTONIC; the child (this binary started with
// --echo-child) computes receive - stamp and sends it back in a small pong. Both processes share
// the clock, so this is the one-way latency itself, not half a round trip.
// Counters: p50_us, p99_us, max_us, missed (no pong within 1 s).
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <iostream>
#include <mutex>
#include <thread>

#include <fastdds/dds/core/LoanableSequence.hpp>

#include "services/runtime/node.hpp"

using namespace naostack;
namespace fdds = eprosima::fastdds::dds;

namespace {

constexpr const char* kPong = "bench/pong";

struct Kind {
  const char* name;
  const char* type;
  const char* profile;
  bool loan;
};
constexpr Kind kKinds[] = {
    {"small_realtime", "nao::Ping", "realtime", false},
    {"image_copy", "nao::CameraImage", "image_copy", false},
    {"image_datasharing", "nao::CameraImage", "image", false},
    {"image_loan", "nao::CameraImage", "image", true},
};

std::string ping_topic(const Kind& k)
{
  return std::string("bench/ping_") + k.name;
}

int domain()
{
  const char* d = std::getenv("NAOSTACK_DOMAIN");
  return d && *d ? std::atoi(d) : 19;
}

runtime::ParticipantOptions options(const char* name)
{
  runtime::ParticipantOptions o;
  o.domain = domain();
  o.robot = "bench";
  o.name = name;
  return o;
}

// ---- child: echo the measured latency back --------------------------------------------------
class EchoListener : public fdds::DataReaderListener {
public:
  EchoListener(const Kind& k, fdds::DataWriter* pong) : kind_(k), pong_(pong)
  {
    sample_.reset(nao::reflect::find_type(k.type)->create());
  }
  void on_data_available(fdds::DataReader* r) override
  {
    const auto* type = nao::reflect::find_type(kind_.type);
    if (kind_.loan) {
      fdds::LoanableSequence<nao::CameraImage> data;
      fdds::SampleInfoSeq infos;
      while (r->take(data, infos, 1) == ReturnCode_t::RETCODE_OK) {
        for (fdds::LoanableCollection::size_type i = 0; i < infos.length(); ++i) {
          if (infos[i].valid_data) reply(data[i].header().stamp_ns(), data[i].header().seq());
        }
        r->return_loan(data, infos);
      }
      return;
    }
    fdds::SampleInfo info;
    while (r->take_next_sample(sample_.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      uint64_t stamp = 0;
      uint32_t seq = 0;
      type->get_header(sample_.get(), stamp, seq);
      reply(stamp, seq);
    }
  }

private:
  void reply(uint64_t stamp, uint32_t seq)
  {
    const uint64_t now = runtime::now_ns();
    nao::Ping pong;
    pong.header().stamp_ns(now - stamp);  // the one-way latency in ns
    pong.header().seq(seq);
    pong_->write(&pong);
  }
  const Kind& kind_;
  fdds::DataWriter* pong_;
  std::unique_ptr<void, void (*)(void*)> sample_{nullptr, [](void*) {}};
};

int run_child(const std::string& kind_name)
{
  const Kind* kind = nullptr;
  for (const auto& k : kKinds) {
    if (kind_name == k.name) kind = &k;
  }
  if (!kind) return 2;
  runtime::Participant p(options("bench_transport_echo"));
  auto* pong = p.create_writer(kPong, "nao::Ping", "realtime");
  EchoListener listener(*kind, pong);
  auto* reader = p.create_reader(ping_topic(*kind), kind->type, kind->profile, &listener);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  int sig = 0;
  sigwait(&set, &sig);
  p.destroy(reader);
  p.destroy(pong);
  return 0;
}

// ---- parent: ping, wait for the pong, collect latencies -------------------------------------
class PongListener : public fdds::DataReaderListener {
public:
  void on_data_available(fdds::DataReader* r) override
  {
    nao::Ping s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mu);
      last_seq = s.header().seq();
      last_latency_ns = s.header().stamp_ns();
      cv.notify_all();
    }
  }
  std::mutex mu;
  std::condition_variable cv;
  uint32_t last_seq = 0;
  uint64_t last_latency_ns = 0;
};

size_t matched(fdds::DataWriter* w)
{
  fdds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return static_cast<size_t>(s.current_count);
}
size_t matched(fdds::DataReader* r)
{
  fdds::SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return static_cast<size_t>(s.current_count);
}

void BM_OneWay(benchmark::State& state, const Kind* kind)
{
  const pid_t child = fork();
  if (child == 0) {
    execl("/proc/self/exe", "bench_transport", "--echo-child", kind->name, nullptr);
    _exit(127);
  }
  {
    runtime::Participant p(options("bench_transport"));
    PongListener pongs;
    auto* pong_reader = p.create_reader(kPong, "nao::Ping", "realtime", &pongs);
    auto* writer = p.create_writer(ping_topic(*kind), kind->type, kind->profile);
    const auto* type = nao::reflect::find_type(kind->type);
    std::unique_ptr<void, void (*)(void*)> sample(type->create(), type->destroy);
    type->fill(sample.get(), 1);

    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while ((matched(writer) == 0 || matched(pong_reader) == 0) && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let the other side match too

    std::vector<double> lat_us;
    uint32_t seq = 0;
    int64_t missed = 0;
    for (auto _ : state) {
      ++seq;
      if (kind->loan) {
        void* loaned = nullptr;
        if (writer->loan_sample(loaned) != ReturnCode_t::RETCODE_OK) {
          state.SkipWithError("loan_sample failed: the type is not plain or data-sharing is off");
          break;
        }
        auto* img = static_cast<nao::CameraImage*>(loaned);
        img->header().seq(seq);
        img->header().stamp_ns(runtime::now_ns());
        writer->write(loaned);
      } else {
        type->set_header(sample.get(), runtime::now_ns(), seq);
        writer->write(sample.get());
      }
      std::unique_lock lock(pongs.mu);
      if (pongs.cv.wait_for(lock, std::chrono::seconds(1), [&] { return pongs.last_seq == seq; })) {
        lat_us.push_back(pongs.last_latency_ns / 1e3);
      } else {
        ++missed;
      }
    }
    std::sort(lat_us.begin(), lat_us.end());
    auto pct = [&](double q) { return lat_us.empty() ? 0.0 : lat_us[static_cast<size_t>(q * (lat_us.size() - 1))]; };
    state.counters["p50_us"] = pct(0.50);
    state.counters["p99_us"] = pct(0.99);
    state.counters["max_us"] = lat_us.empty() ? 0.0 : lat_us.back();
    state.counters["missed"] = static_cast<double>(missed);
    state.counters["bytes"] = kind->type == std::string("nao::Ping") ? 100 : 614400;
    p.destroy(writer);
    p.destroy(pong_reader);
  }
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
}

}  // namespace

int main(int argc, char** argv)
{
  if (argc == 3 && std::strcmp(argv[1], "--echo-child") == 0) {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    return run_child(argv[2]);
  }
  for (const auto& k : kKinds) {
    const bool image = std::strcmp(k.type, "nao::CameraImage") == 0;
    benchmark::RegisterBenchmark(k.name, BM_OneWay, &k)->Iterations(image ? 1000 : 5000)->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
