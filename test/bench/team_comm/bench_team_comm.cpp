// bench_team_comm (issue 18): per team message, pack + send and receive + unpack over a real UDP
// socket on 127.0.0.1 (services/gamecontroller/udp_socket.hpp), p50_us / p99_us from a
// per-message clock; the baseline in the same binary is the naive serialisation of the same
// struct as snprintf text and sscanf (what a first version would do; note its size: over the
// SPL's 128 bytes). And the budget planner over whole simulated games (test/support/team_game.hpp)
// with 5 and 7 players: messages per robot per counted minute and the budget left at the end.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "services/gamecontroller/udp_socket.hpp"
#include "services/team_comm/message.hpp"
#include "services/team_comm/params.hpp"
#include "test/support/params.hpp"
#include "test/support/team_game.hpp"

namespace tc = naostack::team_comm;
namespace gc = naostack::gamecontroller;
using Clock = std::chrono::steady_clock;

namespace {

double us_since(Clock::time_point t0)
{
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

void report(benchmark::State& state, std::vector<double>& t)
{
  if (t.empty()) return;
  std::sort(t.begin(), t.end());
  auto pct = [&](double p) {
    return t[std::min(t.size() - 1, static_cast<size_t>(p * static_cast<double>(t.size())))];
  };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
}

// The fullest message (every obstacle), changing a little per message as a robot's would.
tc::TeamMessage message(uint64_t i)
{
  tc::TeamMessage m;
  m.team = 7;
  m.player = 3;
  m.sequence = static_cast<uint16_t>(i);
  m.time_ms = static_cast<uint32_t>(i * 500);
  m.pose_known = true;
  m.pose_x_mm = static_cast<float>(-2000 + static_cast<double>(i % 4000));
  m.pose_y_mm = 1500;
  m.pose_theta_rad = static_cast<float>(std::numbers::pi / 4);
  m.pose_quality = 0.8f;
  m.ball_seen = true;
  m.ball_x_mm = 812;
  m.ball_y_mm = -230;
  m.ball_age_s = 0.4f;
  m.battery = 0.63f;
  m.hottest_joint_c = 58;
  m.trouble = tc::trouble::camera;
  m.build_id = tc::build_id_of("0.4.1-bench");
  m.obstacle_count = tc::kMaxObstacles;
  for (size_t k = 0; k < tc::kMaxObstacles; ++k) {
    m.obstacles[k] = {static_cast<float>(400 * (k + 1)), static_cast<float>(100 * k), 3};
  }
  return m;
}

// Baseline: every field as text.
size_t text_pack(const tc::TeamMessage& m, char* out, size_t cap)
{
  int n =
      std::snprintf(out, cap,
                    "%u %u %d %d %u %" PRIu32 " %d %.1f %.1f %.4f %.3f %d %.1f %.1f %.2f %.3f %.1f %u %" PRIu32 " %u",
                    m.team, m.player, m.goalkeeper, m.fallen, m.sequence, m.time_ms, m.pose_known, m.pose_x_mm,
                    m.pose_y_mm, m.pose_theta_rad, m.pose_quality, m.ball_seen, m.ball_x_mm, m.ball_y_mm, m.ball_age_s,
                    m.battery, m.hottest_joint_c, m.trouble, m.build_id, m.obstacle_count);
  for (size_t k = 0; k < m.obstacle_count && n > 0 && static_cast<size_t>(n) < cap; ++k) {
    n += std::snprintf(out + n, cap - static_cast<size_t>(n), " %.1f %.1f %u", m.obstacles[k].x_mm, m.obstacles[k].y_mm,
                       m.obstacles[k].sources);
  }
  return n > 0 ? static_cast<size_t>(n) : 0;
}
bool text_unpack(const char* in, tc::TeamMessage& m)
{
  unsigned team, player, seq, trouble, count;
  int gk, fallen, pk, bs, used = 0;
  if (std::sscanf(in, "%u %u %d %d %u %" SCNu32 " %d %f %f %f %f %d %f %f %f %f %f %u %" SCNu32 " %u%n", &team, &player,
                  &gk, &fallen, &seq, &m.time_ms, &pk, &m.pose_x_mm, &m.pose_y_mm, &m.pose_theta_rad, &m.pose_quality,
                  &bs, &m.ball_x_mm, &m.ball_y_mm, &m.ball_age_s, &m.battery, &m.hottest_joint_c, &trouble, &m.build_id,
                  &count, &used) != 20 ||
      count > tc::kMaxObstacles) {
    return false;
  }
  m.team = static_cast<uint8_t>(team);
  m.player = static_cast<uint8_t>(player);
  m.sequence = static_cast<uint16_t>(seq);
  m.trouble = static_cast<uint16_t>(trouble);
  m.obstacle_count = static_cast<uint8_t>(count);
  m.goalkeeper = gk;
  m.fallen = fallen;
  m.pose_known = pk;
  m.ball_seen = bs;
  const char* p = in + used;
  for (size_t k = 0; k < count; ++k) {
    unsigned src;
    int n = 0;
    if (std::sscanf(p, " %f %f %u%n", &m.obstacles[k].x_mm, &m.obstacles[k].y_mm, &src, &n) != 3) return false;
    m.obstacles[k].sources = static_cast<uint8_t>(src);
    p += n;
  }
  return true;
}

struct Loopback {
  gc::UdpSocket tx, rx;
  gc::Endpoint to;
  Loopback()
  {
    rx.bind(gc::make_endpoint("127.0.0.1", 0, "bench receiver"));
    tx.bind(gc::make_endpoint("127.0.0.1", 0, "bench sender"));
    to = gc::make_endpoint("127.0.0.1", rx.local_port(), "bench receiver");
  }
};

// Pack + send; the receive happens outside the clock (so the socket buffer never fills).
template <bool kText> void pack_send(benchmark::State& state)
{
  Loopback l;
  std::vector<double> t;
  t.reserve(1 << 20);
  uint8_t buf[512];
  uint8_t in[512];
  gc::Endpoint from;
  uint64_t i = 0;
  size_t bytes = 0;
  for (auto _ : state) {
    const tc::TeamMessage m = message(i++);
    const auto t0 = Clock::now();
    bytes = kText ? text_pack(m, reinterpret_cast<char*>(buf), sizeof buf) : tc::pack(m, buf, sizeof buf);
    if (bytes == 0 || !l.tx.send_to(l.to, buf, bytes)) state.SkipWithError("pack or send failed");
    t.push_back(us_since(t0));
    if (l.rx.receive(in, sizeof in, from, 1000) <= 0) state.SkipWithError("nothing received");
  }
  report(state, t);
  state.counters["bytes"] = static_cast<double>(bytes);
}

// Receive + unpack; the send happens outside the clock. The datagram is on the socket when the
// clock starts (loopback delivers within sendto), so this is recvfrom + parse, not network time.
template <bool kText> void receive_unpack(benchmark::State& state)
{
  Loopback l;
  std::vector<double> t;
  t.reserve(1 << 20);
  uint8_t buf[512];
  uint8_t in[512];
  gc::Endpoint from;
  uint64_t i = 0, bad = 0;
  for (auto _ : state) {
    const tc::TeamMessage m = message(i++);
    const size_t bytes = kText ? text_pack(m, reinterpret_cast<char*>(buf), sizeof buf) : tc::pack(m, buf, sizeof buf);
    l.tx.send_to(l.to, buf, bytes);
    const auto t0 = Clock::now();
    const long n = l.rx.receive(in, sizeof in - 1, from, 1000);
    bool ok = n > 0;
    if constexpr (kText) {
      in[n > 0 ? n : 0] = 0;
      tc::TeamMessage out;
      ok = ok && text_unpack(reinterpret_cast<const char*>(in), out);
      benchmark::DoNotOptimize(out);
    } else {
      const tc::UnpackResult r = tc::unpack(in, static_cast<size_t>(n > 0 ? n : 0), 7);
      ok = ok && r.ok();
      benchmark::DoNotOptimize(r);
    }
    t.push_back(us_since(t0));
    bad += !ok;
  }
  report(state, t);
  state.counters["rejected"] = static_cast<double>(bad);
}

void BM_PackSend(benchmark::State& s)
{
  pack_send<false>(s);
}
void BM_PackSend_TextBaseline(benchmark::State& s)
{
  pack_send<true>(s);
}
void BM_ReceiveUnpack(benchmark::State& s)
{
  receive_unpack<false>(s);
}
void BM_ReceiveUnpack_TextBaseline(benchmark::State& s)
{
  receive_unpack<true>(s);
}

// The wire format alone, without the socket.
void BM_PackUnpackOnly(benchmark::State& state)
{
  std::vector<double> t;
  t.reserve(1 << 20);
  uint8_t buf[tc::kMaxPayload];
  uint64_t i = 0;
  for (auto _ : state) {
    const tc::TeamMessage m = message(i++);
    const auto t0 = Clock::now();
    const size_t n = tc::pack(m, buf, sizeof buf);
    const auto r = tc::unpack(buf, n, 7);
    benchmark::DoNotOptimize(r);
    t.push_back(us_since(t0));
  }
  report(state, t);
}

// Whole games: 20 min on the clock, 2 + 3 goals, penalties at random (1/min), 5 % of the
// GameController's packets missed by each robot. config/team_comm.yaml as shipped.
void BM_PlannerGame(benchmark::State& state)
{
  const auto p = naostack::test::service_params(tc::params_table(), "team_comm").budget;
  naostack::test::TeamGameScript s;
  s.robots = static_cast<int>(state.range(0));
  naostack::test::TeamGameResult r;
  uint64_t seed = 1;
  double per_min = 0, left = 0, lowest = 1e9, over = 0;
  int games = 0;
  for (auto _ : state) {
    s.seed = seed++;
    r = naostack::test::run_team_game(p, s);
    per_min += r.msgs_per_robot_min();
    left += r.budget_end;
    lowest = std::min(lowest, static_cast<double>(r.lowest_budget));
    over += r.over_budget;
    ++games;
  }
  state.counters["msgs_per_robot_min"] = per_min / games;
  state.counters["budget_left_at_end"] = left / games;
  state.counters["lowest_budget"] = lowest;
  state.counters["over_budget"] = over;
  state.counters["reserve"] = p.reserve;
}

}  // namespace

BENCHMARK(BM_PackSend)->Iterations(20000);
BENCHMARK(BM_PackSend_TextBaseline)->Iterations(20000);
BENCHMARK(BM_ReceiveUnpack)->Iterations(20000);
BENCHMARK(BM_ReceiveUnpack_TextBaseline)->Iterations(20000);
BENCHMARK(BM_PackUnpackOnly)->Iterations(200000);
BENCHMARK(BM_PlannerGame)->Arg(5)->Arg(7)->Iterations(10)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
