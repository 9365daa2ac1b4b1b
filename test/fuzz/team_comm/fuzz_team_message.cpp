// libFuzzer target for the team message parser (docs/team-messages.md): any datagram, any team.
// Properties checked (a crash or abort is a finding):
//   - unpack never reads outside the input (ASan: libFuzzer hands over exactly `size` bytes) and
//     never runs into UB (UBSan);
//   - a rejected datagram has a reason naming what is wrong; an accepted one is at most 128
//     bytes, and packing its message gives the input back byte for byte (one encoding per message);
//   - the tracker counts every datagram exactly once (accepted, own echo or a drop reason).
// Seeds: valid messages of every shape, written at start-up into $NAOSTACK_FUZZ_SEED_DIR (run.sh
// sets it): no binary seed files in the repository.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "services/team_comm/message.hpp"
#include "services/team_comm/tracker.hpp"

using namespace naostack::team_comm;

namespace {

constexpr uint8_t kTeam = 7;

TeamMessage seed_message(int k)
{
  TeamMessage m;
  m.team = kTeam;
  m.player = static_cast<uint8_t>(1 + k % kMaxPlayerNumber);
  m.goalkeeper = k % 5 == 0;
  m.fallen = k % 3 == 0;
  m.sequence = static_cast<uint16_t>(65530 + k);
  m.time_ms = 1000u * static_cast<uint32_t>(k);
  m.pose_known = k % 2 == 0;
  m.pose_x_mm = static_cast<float>(-4500 + 700 * k);
  m.pose_y_mm = static_cast<float>(3000 - 450 * k);
  m.pose_theta_rad = static_cast<float>(-3.14159 + 0.5 * k);
  m.pose_quality = static_cast<float>(k % 11) / 10;
  m.ball_seen = k % 4 != 1;
  m.ball_x_mm = static_cast<float>(100 * k);
  m.ball_y_mm = static_cast<float>(-50 * k);
  m.ball_age_s = 0.37f * static_cast<float>(k);
  m.battery = 0.1f * static_cast<float>(k % 10);
  m.hottest_joint_c = static_cast<float>(40 + 3 * k);
  m.trouble = static_cast<uint16_t>(1u << (k % 14));
  m.build_id = build_id_of("seed-" + std::to_string(k));
  m.obstacle_count = static_cast<uint8_t>(k % (kMaxObstacles + 1));
  for (size_t i = 0; i < kMaxObstacles; ++i) {
    m.obstacles[i] = {static_cast<float>(300 * (i + 1)), static_cast<float>(-200 * k),
                      static_cast<uint8_t>((i + k) % 16)};
  }
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  const char* dir = std::getenv("NAOSTACK_FUZZ_SEED_DIR");
  if (!dir || !*dir) return 0;
  for (int k = 0; k < 14; ++k) {
    uint8_t b[kMaxPayload];
    const size_t n = pack(seed_message(k), b, sizeof b);
    std::ofstream(std::string(dir) + "/seed" + std::to_string(k), std::ios::binary)
        .write(reinterpret_cast<const char*>(b), static_cast<std::streamsize>(n));
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  static TeammateTracker tracker(kTeam, 1);
  static uint64_t fed = 0;
  for (const uint8_t team : {kTeam, size > 3 ? data[3] : uint8_t{0}}) {
    const UnpackResult r = unpack(data, size, team);
    if (!r.ok()) {
      if (r.what.empty()) std::abort();
      continue;
    }
    if (size > kMaxPayload || size != packed_size(r.message)) std::abort();
    const TeamMessage& m = r.message;
    if (!std::isfinite(m.pose_theta_rad) || std::fabs(m.pose_theta_rad) > 3.1416f) std::abort();
    if (m.pose_quality < 0 || m.pose_quality > 1 || m.battery < 0 || m.battery > 1) std::abort();
    uint8_t out[kMaxPayload];
    if (pack(m, out, sizeof out) != size || std::memcmp(out, data, size) != 0) std::abort();
  }
  tracker.receive(data, size, static_cast<double>(fed) * 0.01);
  ++fed;
  const RxStats& s = tracker.stats();
  if (s.accepted + s.own_echo + s.dropped() != fed) std::abort();
  for (uint8_t p = 1; p <= kMaxPlayerNumber; ++p) {
    const Teammate& t = tracker.teammate(p);
    if (t.loss_ratio() < 0 || t.loss_ratio() > 1) std::abort();
  }
  return 0;
}
