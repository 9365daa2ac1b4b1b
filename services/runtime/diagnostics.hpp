// One way for a node to say something on stderr: a severity, the node's name as prefix, and a
// rate limit per key, so a fault that repeats 83 times a second prints one line a second and says
// how many it held back. Node::diag() uses it; DDS-free, so libraries' tools can use it too.
//
//   [us_obstacles] warning: nao/sensors sonar_m (seq 12, left nan, right 0.4) skipped: ... (+82 more)
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

namespace naostack::runtime {

enum class Severity { info, warning, error };
const char* severity_name(Severity s);

class Diagnostics {
public:
  // `prefix`: the node's name. At most one line per key per `min_interval`; `out` is stderr
  // unless a test gives its own stream.
  // `clock` replaces the steady clock (tests).
  using Clock = std::function<std::chrono::steady_clock::time_point()>;
  explicit Diagnostics(std::string prefix, std::chrono::nanoseconds min_interval = std::chrono::seconds(1),
                       std::ostream* out = nullptr, Clock clock = {});

  // Prints `message` under `key` unless that key printed within the interval; then it is only
  // counted, and the next line of that key says how many were held back.
  void report(Severity severity, std::string_view key, std::string_view message);
  // As report(), but `make` builds the message only when it is printed (hot paths: no string is
  // built for a line that is held back).
  void report(Severity severity, std::string_view key, const std::function<std::string()>& make);

  // Lines printed and held back so far, over every key.
  uint64_t printed() const;
  uint64_t held_back() const;

private:
  struct KeyState {
    std::chrono::steady_clock::time_point last{};
    bool ever = false;
    uint64_t held = 0;
  };
  // True (and the count of held-back lines in `held`) when the key may print now.
  bool due(std::string_view key, uint64_t& held);
  void emit(Severity severity, std::string_view message, uint64_t held);

  std::string prefix_;
  std::chrono::nanoseconds min_interval_;
  std::ostream* out_;
  Clock clock_;
  mutable std::mutex mu_;
  std::map<std::string, KeyState, std::less<>> keys_;
  uint64_t printed_ = 0;
  uint64_t held_total_ = 0;
};

}  // namespace naostack::runtime
