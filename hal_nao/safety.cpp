#include "hal_nao/safety.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace naostack::lola {

const char* to_string(SafetyState s)
{
  switch (s) {
    case SafetyState::Commanded:
      return "commanded";
    case SafetyState::Holding:
      return "holding";
    case SafetyState::SittingDown:
      return "sitting down";
    case SafetyState::Limp:
      return "limp";
  }
  return "?";
}

bool valid(const JointTargets& t)
{
  for (size_t i = 0; i < kJointCount; ++i) {
    if (!std::isfinite(t.position_rad[i]) || !std::isfinite(t.stiffness[i])) return false;
    if (t.stiffness[i] < 0.0f || t.stiffness[i] > 1.0f) return false;
  }
  return true;
}

const runtime::ParamTable<SafetyConfig>& safety_table()
{
  using runtime::at_least;
  using runtime::in;
  static const auto t =
      runtime::ParamTable<SafetyConfig>()
          .number("hold_after_cycles", &SafetyConfig::hold_after_cycles, in(1, 1000), "frames",
                  "frames without a fresh joint command before holding the measured positions")
          .number("sit_after_s", &SafetyConfig::sit_after_s, runtime::above(0), "s",
                  "commanding side gone this long: sit down")
          .number("sit_duration_s", &SafetyConfig::sit_duration_s, at_least(0), "s",
                  "interpolation to the sitting pose (\"about 2 s\")")
          .number("hold_stiffness", &SafetyConfig::hold_stiffness, in(0, 1), "",
                  "low stiffness while holding the measured positions")
          .number("sit_stiffness", &SafetyConfig::sit_stiffness, in(0, 1), "",
                  "stiffness while moving to the sitting pose")
          .numbers("sit_pose_rad", &SafetyConfig::sit_pose, runtime::any_number(), kJointCount, kJointCount, "rad",
                   "sitting pose, LoLA joint order (HeadYaw .. RHand): arms on the thighs, legs folded")
          .numbers("eye_rgb", &SafetyConfig::eye_rgb, in(0, 1), 3, 3, "",
                   "both eyes (red, green, blue) while sitting down and limp");
  return t;
}

Safety::Safety(const SafetyConfig& config) : config_(config)
{
  if (const std::string what = safety_table().check(config_); !what.empty()) {
    throw std::invalid_argument("hal_nao safety config: " + what);
  }
}

void Safety::reset()
{
  // The command from before the reconnect is stale; the time since it still counts, so a
  // robot whose motion was gone before the reconnect sits down as soon as it is due.
  have_command_ = false;
  state_ = SafetyState::Holding;
  latch_pending_ = true;
  cycles_without_command_ = config_.hold_after_cycles + 1;
}

void Safety::enter(SafetyState s, uint64_t t_ns, const std::array<float, kJointCount>& measured)
{
  // Holding latches the measured positions once; sitting down then starts from the held pose,
  // not from wherever the joints sagged to at low stiffness.
  if (s == SafetyState::Holding) latched_ = measured;
  state_ = s;
  state_since_ns_ = t_ns;
  latch_pending_ = false;
}

SafetyState Safety::step(uint64_t t_ns, const std::array<float, kJointCount>& measured, const JointTargets* fresh,
                         ActuatorCommand& out)
{
  if (!ever_stepped_) {
    ever_stepped_ = true;
    last_command_ns_ = t_ns;
    state_since_ns_ = t_ns;
  }
  if (fresh) {
    command_ = *fresh;
    have_command_ = true;
    cycles_without_command_ = 0;
    last_command_ns_ = t_ns;
    state_ = SafetyState::Commanded;
    latch_pending_ = false;
  } else if (cycles_without_command_ < 0xffffffffu) {
    ++cycles_without_command_;
  }

  const double since_command_s = static_cast<double>(t_ns - last_command_ns_) * 1e-9;
  switch (state_) {
    case SafetyState::Commanded:
      if (!have_command_ || cycles_without_command_ > config_.hold_after_cycles) {
        enter(SafetyState::Holding, t_ns, measured);
      }
      break;
    case SafetyState::Holding:
      if (latch_pending_) enter(SafetyState::Holding, t_ns, measured);
      if (since_command_s >= config_.sit_after_s) enter(SafetyState::SittingDown, t_ns, measured);
      break;
    case SafetyState::SittingDown:
      if (static_cast<double>(t_ns - state_since_ns_) * 1e-9 >= config_.sit_duration_s) {
        enter(SafetyState::Limp, t_ns, measured);
      }
      break;
    case SafetyState::Limp:
      break;
  }

  switch (state_) {
    case SafetyState::Commanded:
      out.position_rad = command_.position_rad;
      out.stiffness = command_.stiffness;
      out.sonar_enable = command_.sonar_enable;
      break;
    case SafetyState::Holding:
      out.position_rad = latched_;
      out.stiffness.fill(config_.hold_stiffness);
      break;
    case SafetyState::SittingDown: {
      const double d = config_.sit_duration_s > 0 ? config_.sit_duration_s : 1e-9;
      double a = static_cast<double>(t_ns - state_since_ns_) * 1e-9 / d;
      a = a < 0 ? 0 : (a > 1 ? 1 : a);
      // Cosine ramp: no velocity jump at either end.
      const float w = static_cast<float>(0.5 - 0.5 * std::cos(a * M_PI));
      for (size_t i = 0; i < kJointCount; ++i) {
        out.position_rad[i] = latched_[i] + w * (config_.sit_pose[i] - latched_[i]);
      }
      out.stiffness.fill(config_.sit_stiffness);
      break;
    }
    case SafetyState::Limp:
      std::copy(config_.sit_pose.begin(), config_.sit_pose.end(), out.position_rad.begin());
      out.stiffness.fill(0.0f);
      break;
  }
  if (state_ == SafetyState::SittingDown || state_ == SafetyState::Limp) {
    for (size_t c = 0; c < 3; ++c) {
      for (size_t i = 0; i < 8; ++i) {
        out.l_eye[c * 8 + i] = config_.eye_rgb[c];
        out.r_eye[c * 8 + i] = config_.eye_rgb[c];
      }
    }
  }
  return state_;
}

}  // namespace naostack::lola
