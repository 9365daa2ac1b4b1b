#include "services/common/realtime/realtime.hpp"

#include <cerrno>
#include <cstring>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace naostack::realtime {

namespace {

std::string allowed_cpus()
{
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return "unknown";
  std::string list;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    if (!list.empty()) list += ",";
    list += std::to_string(c);
  }
  return list;
}

}  // namespace

std::string set_fifo(int priority)
{
  if (priority == 0) return "";
  if (priority < sched_get_priority_min(SCHED_FIFO) || priority > sched_get_priority_max(SCHED_FIFO)) {
    return "SCHED_FIFO priority " + std::to_string(priority) + " is outside " +
           std::to_string(sched_get_priority_min(SCHED_FIFO)) + ".." +
           std::to_string(sched_get_priority_max(SCHED_FIFO));
  }
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (rc == 0) return "";
  return "SCHED_FIFO priority " + std::to_string(priority) + " not permitted (" + std::strerror(rc) +
         "): grant CAP_SYS_NICE or an rtprio limit";
}

std::string pin_to_cpu(int cpu)
{
  if (cpu < 0) return "";
  if (cpu >= CPU_SETSIZE) return "CPU " + std::to_string(cpu) + " does not exist";
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  if (rc == 0) return "";
  return "cannot pin to CPU " + std::to_string(cpu) + " (" + std::strerror(rc) + "); this process may use CPUs " +
         allowed_cpus();
}

std::string lower_to_idle()
{
  sched_param sp{};
  sp.sched_priority = 0;
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &sp) == 0) return "SCHED_IDLE";
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  if (setpriority(PRIO_PROCESS, tid, 19) == 0) return "nice 19";
  return std::string("normal (could not lower: ") + std::strerror(errno) + ")";
}

}  // namespace naostack::realtime
