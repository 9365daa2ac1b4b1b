#include "hal_nao/safety.hpp"

#include <cmath>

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

std::array<float, kJointCount> default_sit_pose()
{
  std::array<float, kJointCount> p{};
  // Arms resting forward on the thighs, legs folded (hip -50 deg, knee 121 deg, ankle -69 deg).
  p[LShoulderPitch] = 0.9f;
  p[LShoulderRoll] = 0.1f;
  p[LElbowYaw] = -1.4f;
  p[LElbowRoll] = -0.9f;
  p[RShoulderPitch] = 0.9f;
  p[RShoulderRoll] = -0.1f;
  p[RElbowYaw] = 1.4f;
  p[RElbowRoll] = 0.9f;
  p[LHipPitch] = -0.87f;
  p[LKneePitch] = 2.11f;
  p[LAnklePitch] = -1.2f;
  p[RHipPitch] = -0.87f;
  p[RKneePitch] = 2.11f;
  p[RAnklePitch] = -1.2f;
  return p;
}

Safety::Safety(const SafetyConfig& config) : config_(config)
{}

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
      out.position_rad = config_.sit_pose;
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
