#pragma once

#include <cstdint>
#include <ctime>

namespace naostack::runtime {

// The robot clock: CLOCK_MONOTONIC in ns, the time domain of LoLA frames and every header stamp.
// Header-only and DDS-free, so the plain libraries (hal codec/bridge, logger core, supervisor,
// LoLA simulator) use it as well as the nodes.
inline uint64_t now_ns()
{
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<uint64_t>(ts.tv_nsec);
}

}  // namespace naostack::runtime
