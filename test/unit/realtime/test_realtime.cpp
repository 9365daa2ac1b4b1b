// services/common/realtime: what a thread gets, and what a refusal says.
#include <gtest/gtest.h>

#include <sched.h>

#include <string>
#include <thread>

#include "services/common/realtime/realtime.hpp"

using namespace naostack;

namespace {

int first_allowed_cpu()
{
  cpu_set_t set;
  CPU_ZERO(&set);
  EXPECT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) return c;
  }
  return -1;
}

}  // namespace

TEST(Realtime, PinsTheCallingThreadOnly)
{
  const int cpu = first_allowed_cpu();
  ASSERT_GE(cpu, 0);
  std::thread t([cpu] {
    EXPECT_EQ(realtime::pin_to_cpu(cpu), "");
    cpu_set_t set;
    CPU_ZERO(&set);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(set), &set), 0);
    EXPECT_EQ(CPU_COUNT(&set), 1);
    EXPECT_TRUE(CPU_ISSET(cpu, &set));
    EXPECT_EQ(sched_getcpu(), cpu);
  });
  t.join();
  cpu_set_t mine;
  CPU_ZERO(&mine);
  ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(mine), &mine), 0);
  cpu_set_t process;
  CPU_ZERO(&process);
  ASSERT_EQ(sched_getaffinity(0, sizeof(process), &process), 0);
  EXPECT_EQ(CPU_COUNT(&mine), CPU_COUNT(&process));  // the test's own thread was left alone
}

TEST(Realtime, MinusOneLeavesTheAffinityAlone)
{
  std::thread t([] {
    cpu_set_t before;
    CPU_ZERO(&before);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(before), &before), 0);
    EXPECT_EQ(realtime::pin_to_cpu(-1), "");
    cpu_set_t after;
    CPU_ZERO(&after);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof(after), &after), 0);
    EXPECT_TRUE(CPU_EQUAL(&before, &after));
  });
  t.join();
}

TEST(Realtime, ACpuThatIsNotThereIsRefusedWithTheAllowedOnes)
{
  std::thread t([] {
    const std::string e = realtime::pin_to_cpu(CPU_SETSIZE - 1);
    EXPECT_NE(e.find("cannot pin to CPU " + std::to_string(CPU_SETSIZE - 1)), std::string::npos) << e;
    EXPECT_NE(e.find("this process may use CPUs " + std::to_string(first_allowed_cpu())), std::string::npos) << e;
    EXPECT_NE(realtime::pin_to_cpu(CPU_SETSIZE).find("does not exist"), std::string::npos);
  });
  t.join();
}

TEST(Realtime, FifoPriorityOutOfRangeIsNamed)
{
  std::thread t([] {
    EXPECT_EQ(realtime::set_fifo(0), "");  // 0: leave it
    int policy = -1;
    sched_param p{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &p), 0);
    EXPECT_EQ(policy, SCHED_OTHER);
    EXPECT_EQ(realtime::set_fifo(150), "SCHED_FIFO priority 150 is outside 1..99");
    EXPECT_EQ(realtime::set_fifo(-3), "SCHED_FIFO priority -3 is outside 1..99");
  });
  t.join();
}

TEST(Realtime, FifoIsGrantedOrTheRefusalSaysHowToGrantIt)
{
  std::thread t([] {
    const std::string e = realtime::set_fifo(10);
    int policy = -1;
    sched_param p{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &p), 0);
    if (e.empty()) {
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(p.sched_priority, 10);
    } else {
      EXPECT_EQ(policy, SCHED_OTHER);
      EXPECT_NE(e.find("not permitted"), std::string::npos) << e;
      EXPECT_NE(e.find("CAP_SYS_NICE"), std::string::npos) << e;
    }
  });
  t.join();
}

TEST(Realtime, IdleIsSchedIdleOrNiceOrSaysWhy)
{
  std::thread t([] {
    const std::string got = realtime::lower_to_idle();
    int policy = -1;
    sched_param p{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &p), 0);
    if (got == "SCHED_IDLE") {
      EXPECT_EQ(policy, SCHED_IDLE);
    } else {
      EXPECT_TRUE(got == "nice 19" || got.rfind("normal (could not lower: ", 0) == 0) << got;
    }
  });
  t.join();
}
