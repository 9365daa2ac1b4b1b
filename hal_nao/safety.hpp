// The hal_nao safety sequence (issue 3, DESIGN.md §6 "no public client relies on LoLA tolerating
// silence"): what hal_nao answers LoLA when the commanding side (motion) stops talking.
//
//   Commanded    a fresh JointCommand within the last hold_after_cycles frames: send it
//   Holding      none for longer: hold the positions measured when it stopped, low stiffness
//   SittingDown  none for sit_after_s: interpolate to the sitting pose over sit_duration_s
//   Limp         sat down: stiffness 0, eyes in the safety colour (also while sitting down)
//
// A fresh command returns to Commanded from any state. After a LoLA (re)connect the sequence
// restarts in Holding from the measured positions: a command from before is never replayed.
// Plain C++, no I/O, no allocation: one step() per LoLA frame.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "hal_nao/lola_codec.hpp"
#include "services/runtime/param_table.hpp"

namespace naostack::lola {

enum class SafetyState : uint8_t { Commanded = 0, Holding = 1, SittingDown = 2, Limp = 3 };
const char* to_string(SafetyState s);

// The sequence's parameters; keys, limits, units and meaning are safety_table(), the values
// config/hal_nao.yaml (safety.*).
struct SafetyConfig {
  uint32_t hold_after_cycles;   // frames without a fresh command before holding
  double sit_after_s;           // commanding side gone this long: sit down
  double sit_duration_s;        // interpolation to the sitting pose
  float hold_stiffness;         // low stiffness while holding
  float sit_stiffness;          // enough to move the legs while sitting down
  std::vector<float> sit_pose;  // kJointCount values, LoLA joint order
  std::vector<float> eye_rgb;   // 3 values: both eyes while sitting down and limp
};

// Keys (under safety.), limits, units and meaning of SafetyConfig.
const runtime::ParamTable<SafetyConfig>& safety_table();

// The joint part of a command, as it reaches the cycle (from nao/joint_command).
struct JointTargets {
  std::array<float, kJointCount> position_rad{};
  std::array<float, kJointCount> stiffness{};
  std::array<bool, 2> sonar_enable{true, true};
};

// Checks a command: every value finite, stiffness within 0..1. False names nothing: the
// caller counts it.
bool valid(const JointTargets& t);

class Safety {
public:
  // Throws std::invalid_argument naming the key when a value is outside safety_table()'s limits.
  explicit Safety(const SafetyConfig& config);

  // One LoLA frame at t_ns with the measured joint positions; fresh is the command received
  // since the last frame, or null. Writes Position, Stiffness, Sonar and (in SittingDown/Limp)
  // the eye colours into out; other LEDs are left as they are.
  SafetyState step(uint64_t t_ns, const std::array<float, kJointCount>& measured, const JointTargets* fresh,
                   ActuatorCommand& out);
  // LoLA (re)connected: start from the safe state; the last command is forgotten.
  void reset();

  SafetyState state() const { return state_; }
  const SafetyConfig& config() const { return config_; }

private:
  void enter(SafetyState s, uint64_t t_ns, const std::array<float, kJointCount>& measured);

  SafetyConfig config_;
  SafetyState state_ = SafetyState::Holding;
  bool have_command_ = false;
  bool latch_pending_ = true;  // Holding: latch the measured positions at the next step
  JointTargets command_{};
  uint32_t cycles_without_command_ = 0;
  bool ever_stepped_ = false;
  uint64_t last_command_ns_ = 0;  // or the first step's time, if nothing was ever commanded
  uint64_t state_since_ns_ = 0;
  std::array<float, kJointCount> latched_{};
};

}  // namespace naostack::lola
