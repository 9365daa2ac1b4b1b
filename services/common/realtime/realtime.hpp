#pragma once
// Scheduling of the calling thread: what hal_nao's LoLA cycle, the LoLA simulator and the
// logger's writer ask of the kernel. Each call returns an empty string when granted and
// otherwise names what was refused and why, for the caller's warning: a robot that runs without
// real-time scheduling still runs, and says so.

#include <string>

namespace naostack::realtime {

// SCHED_FIFO at `priority` (1..99). 0 leaves the thread as it is and returns "".
std::string set_fifo(int priority);

// Pins the calling thread to CPU `cpu`. -1 leaves the affinity as it is and returns "". A CPU the
// process may not use (offline, outside its cpuset) is refused with the CPUs it may use.
std::string pin_to_cpu(int cpu);

// SCHED_IDLE, or nice 19 where SCHED_IDLE is refused. Returns what the thread got:
// "SCHED_IDLE", "nice 19" or "normal (could not lower: <reason>)".
std::string lower_to_idle();

}  // namespace naostack::realtime
