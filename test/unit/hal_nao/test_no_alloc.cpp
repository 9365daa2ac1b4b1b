// "The cycle path allocates nothing" (issue 3), checked: malloc, calloc, realloc, the aligned
// allocators and operator new are replaced for the whole process (shared libraries included) and
// counted, per thread. The last case runs the whole cycle
// of the hal_nao node: the copy into nao::SensorFrame and Fast DDS's write to a real reader.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <new>
#include <thread>

#include <pthread.h>
#include <sys/prctl.h>

#include <fastcdr/FastBuffer.h>

#include "hal_nao/lola_bridge.hpp"
#include "hal_nao/node.hpp"
#include "lola_bytes.hpp"
#include "services/runtime/params.hpp"
#include "sim/lola/lola_simulator.hpp"
#include "test/support/dds.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<uint64_t> g_allocs_here{0};   // in the thread that enabled counting
std::atomic<uint64_t> g_allocs_cycle{0};  // in the hal_lola_cycle thread
thread_local bool t_is_test_thread = false;

void count()
{
  if (!g_counting.load(std::memory_order_relaxed)) return;
  if (t_is_test_thread) {
    ++g_allocs_here;
    return;
  }
  char name[16] = {};
  prctl(PR_GET_NAME, name, 0, 0, 0);
  if (std::strcmp(name, "hal_lola_cycle") == 0) ++g_allocs_cycle;
}
}  // namespace

// The allocator's entry points, replaced for the whole process: the executable's definitions
// interpose glibc's, so calls from shared libraries (Fast DDS, fastcdr, libstdc++) count too.
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void* malloc(size_t n)
{
  count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size)
{
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n)
{
  count();
  return __libc_realloc(p, n);
}
void* memalign(size_t alignment, size_t n)
{
  count();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(size_t alignment, size_t n)
{
  return memalign(alignment, n);
}
int posix_memalign(void** out, size_t alignment, size_t n)
{
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = memalign(alignment, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
void* operator new(size_t n)
{
  if (void* p = malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n)
{
  return operator new(n);
}
void* operator new(size_t n, std::align_val_t a)
{
  if (void* p = memalign(static_cast<size_t>(a), n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n, std::align_val_t a)
{
  return operator new(n, a);
}
// These replacements pair new with free() by design; GCC flags the pair where it inlines them.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept
{
  std::free(p);
}
void operator delete[](void* p) noexcept
{
  std::free(p);
}
void operator delete(void* p, size_t) noexcept
{
  std::free(p);
}
void operator delete[](void* p, size_t) noexcept
{
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept
{
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept
{
  std::free(p);
}
void operator delete(void* p, size_t, std::align_val_t) noexcept
{
  std::free(p);
}
void operator delete[](void* p, size_t, std::align_val_t) noexcept
{
  std::free(p);
}

using namespace naostack;
using namespace std::chrono_literals;

TEST(NoAlloc, CounterSeesMallocAndNew)
{
  t_is_test_thread = true;
  g_allocs_here = 0;
  g_counting = true;
  {
    auto v = std::make_unique<std::array<int, 10>>();  // operator new
    msgpack::zone z(1024);                             // ::malloc inside msgpack's header code
    const char bytes[] = {static_cast<char>(0x91), 0x01};
    auto oh = msgpack::unpack(bytes, sizeof(bytes));  // what the decoder avoids
    (void)v;
    (void)oh;
  }
  const uint64_t in_this_binary = g_allocs_here.load();
  {
    eprosima::fastcdr::FastBuffer b;  // reserve() is in libfastcdr.so and calls malloc there
    ASSERT_TRUE(b.reserve(256));
  }
  g_counting = false;
  t_is_test_thread = false;
  EXPECT_GE(in_this_binary, 3u);
  EXPECT_GE(g_allocs_here.load(), in_this_binary + 1) << "an allocation inside a shared library was not counted";
}

// The bridge as the robot runs it (config/hal_nao.yaml).
lola::BridgeConfig robot_config()
{
  return lola::bridge_table().read(runtime::Params::load(runtime::config_dir() / "hal_nao.yaml"));
}

TEST(NoAlloc, DecodeEncodeAndSafetyStepAllocateNothing)
{
  const auto frame = lola_bytes::sensor_frame();
  lola::SensorDecoder d;
  lola::SensorFrame f;
  lola::Safety safety(robot_config().safety);
  lola::ActuatorCommand out;
  std::array<uint8_t, lola::kMaxActuatorBytes> buf{};
  lola::TripleBuffer<lola::JointTargets> in;
  lola::JointTargets t;
  t.stiffness.fill(0.5f);
  ASSERT_TRUE(d.decode(frame.data(), frame.size(), f).ok());  // warm-up
  t_is_test_thread = true;
  g_allocs_here = 0;
  g_counting = true;
  uint64_t now = 0;
  for (int i = 0; i < 200; ++i) {
    now += 12'000'000;
    ASSERT_TRUE(d.decode(frame.data(), frame.size(), f).ok());
    if (i % 50 == 0) in.write(t);
    lola::JointTargets fresh;
    const bool got = in.read(fresh);
    safety.step(now, f.position_rad, got ? &fresh : nullptr, out);
    ASSERT_GT(lola::encode_actuators(out, lola::kAllActuators, buf.data(), buf.size()), 0u);
  }
  g_counting = false;
  t_is_test_thread = false;
  EXPECT_EQ(g_allocs_here.load(), 0u);
}

// A LoLA simulator serving a socket in a folder of the test's own, started; stopped when it goes.
struct SimInTempDir {
  test::TempDir dir;
  std::string socket;
  std::unique_ptr<lola_sim::LolaSimulator> sim;
  explicit SimInTempDir(const std::string& prefix) : dir(prefix), socket((dir / "robocup").string())
  {
    lola_sim::LolaSimOptions so;
    so.socket_path = socket;
    sim = std::make_unique<lola_sim::LolaSimulator>(so);
    sim->start();
  }
  ~SimInTempDir() { sim->stop(); }
};

TEST(NoAlloc, TheCycleThreadAllocatesNothingInSteadyState)
{
  SimInTempDir lola("hal_noalloc");
  struct Sink : lola::FrameSink {
    std::atomic<uint64_t> frames{0};
    void on_frame(const lola::SensorFrame&, uint64_t, uint64_t) override { ++frames; }
  } sink;
  lola::BridgeConfig bc = robot_config();
  bc.socket_path = lola.socket;  // the simulator's, in the test's folder
  bc.realtime_priority = 0;      // a test process may not have SCHED_FIFO
  bc.lock_memory = false;        // nor mlockall
  bc.safety.sit_after_s = 0.3;   // go through holding, sitting and limp while counting
  bc.safety.sit_duration_s = 0.3;
  lola::LolaBridge bridge(bc, &sink);
  bridge.start();
  for (int i = 0; i < 300 && sink.frames < 5; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_GE(sink.frames.load(), 5u);
  g_allocs_cycle = 0;
  g_counting = true;
  lola::JointTargets t;
  t.stiffness.fill(0.5f);
  for (int i = 0; i < 20; ++i) {
    bridge.set_joint_targets(t);
    std::this_thread::sleep_for(12ms);
  }
  std::this_thread::sleep_for(800ms);
  g_counting = false;
  EXPECT_GT(sink.frames.load(), 60u);
  EXPECT_EQ(bridge.stats().safety_state, lola::SafetyState::Limp);
  EXPECT_EQ(g_allocs_cycle.load(), 0u);
  bridge.stop();
}

// The node's cycle: decode, safety, the copy into nao::SensorFrame, DataWriter::write with a
// matched reader on another participant (data-sharing, as between processes on the robot) and
// the reply. Commands arrive over DDS meanwhile, so the safety sequence runs too.
TEST(NoAlloc, TheNodesCycleWithDdsAllocatesNothingInSteadyState)
{
  SimInTempDir lola("hal_noalloc_node");
  const auto overlay =
      lola.dir.write("hal_nao.yaml",
                     "socket_path: " + lola.socket + "\nrealtime_priority: 0\nlock_memory: false\ncycle_cpu: -1\n");
  auto params = runtime::Params::load(runtime::config_dir() / "hal_nao.yaml", {overlay});
  // The reader is another process on the robot: without intra-process delivery its callback
  // runs on its own thread, as there, and not inside hal's write().
  test::intra_process_delivery(false);
  runtime::Participant hal_participant(test::participant_options("noalloc", "hal"));
  runtime::NodeContext hal_ctx{hal_participant, params, "hal_nao", false};
  hal_nao::HalNode hal(hal_ctx);

  struct Peer : runtime::Node {
    std::atomic<uint64_t> received{0};
    runtime::Publication<nao::JointCommand>* commands = nullptr;
    explicit Peer(runtime::NodeContext& c) : Node(c)
    {
      subscribe(topics::sensors, [this](const nao::SensorFrame&) { ++received; });
      commands = &publish(topics::joint_command);
    }
  };
  runtime::Participant peer_participant(test::participant_options("noalloc", "peer"));
  runtime::Params empty;
  runtime::NodeContext peer_ctx{peer_participant, empty, "peer", false};
  Peer peer(peer_ctx);

  // Warm up: discovery done, the reader matched and receiving, the writer's pool in use.
  for (int i = 0; i < 500 && peer.received < 50; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_GE(peer.received.load(), 50u) << "nao/sensors never reached the reader";

  const uint64_t frames0 = hal.bridge().stats().frames;
  const uint64_t received0 = peer.received;
  g_allocs_cycle = 0;
  g_counting = true;
  nao::JointCommand c;
  c.stiffness().fill(0.4f);
  for (int i = 0; i < 40; ++i) {
    peer.commands->publish(c);
    std::this_thread::sleep_for(12ms);
  }
  std::this_thread::sleep_for(500ms);
  g_counting = false;

  const uint64_t frames = hal.bridge().stats().frames - frames0;
  // About 80 frames in that second; a loaded machine may lose some, none may allocate.
  EXPECT_GT(frames, 30u);
  EXPECT_GT(peer.received.load() - received0, 30u);
  EXPECT_GT(hal.bridge().stats().commands, 0u) << "no command reached the cycle";
  EXPECT_EQ(g_allocs_cycle.load(), 0u) << "allocations in the hal_lola_cycle thread over " << frames << " frames";
  peer.shutdown();
  hal.shutdown();
}
