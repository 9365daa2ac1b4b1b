// The LoLA wire layout (NAO V6, DESIGN.md §6): array sizes, joint/touch/FSR order, map keys.
// Shared by the hal_nao codec and the LoLA simulator; every array is indexed by these enums,
// never by bare numbers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace naostack::lola {

// LoLA sends exactly this many bytes per sensor frame (a msgpack map of float32 arrays).
inline constexpr size_t kSensorFrameBytes = 896;
// LoLA's cycle: one sensor frame every 12 ms (83 Hz).
inline constexpr int64_t kCyclePeriodNs = 12'000'000;

inline constexpr size_t kJointCount = 25;
inline constexpr size_t kTouchCount = 14;
inline constexpr size_t kFsrCount = 8;
inline constexpr size_t kBatteryCount = 4;

enum Joint : uint8_t {
  HeadYaw,
  HeadPitch,
  LShoulderPitch,
  LShoulderRoll,
  LElbowYaw,
  LElbowRoll,
  LWristYaw,
  LHipYawPitch,
  LHipRoll,
  LHipPitch,
  LKneePitch,
  LAnklePitch,
  LAnkleRoll,
  RHipRoll,
  RHipPitch,
  RKneePitch,
  RAnklePitch,
  RAnkleRoll,
  RShoulderPitch,
  RShoulderRoll,
  RElbowYaw,
  RElbowRoll,
  RWristYaw,
  LHand,
  RHand,
};
inline constexpr std::array<std::string_view, kJointCount> kJointNames =
    {"HeadYaw",      "HeadPitch",  "LShoulderPitch", "LShoulderRoll", "LElbowYaw",      "LElbowRoll",    "LWristYaw",
     "LHipYawPitch", "LHipRoll",   "LHipPitch",      "LKneePitch",    "LAnklePitch",    "LAnkleRoll",    "RHipRoll",
     "RHipPitch",    "RKneePitch", "RAnklePitch",    "RAnkleRoll",    "RShoulderPitch", "RShoulderRoll", "RElbowYaw",
     "RElbowRoll",   "RWristYaw",  "LHand",          "RHand"};

enum Touch : uint8_t {
  ChestBoard_Button,
  Head_Touch_Front,
  Head_Touch_Middle,
  Head_Touch_Rear,
  LFoot_Bumper_Left,
  LFoot_Bumper_Right,
  LHand_Touch_Back,
  LHand_Touch_Left,
  LHand_Touch_Right,
  RFoot_Bumper_Left,
  RFoot_Bumper_Right,
  RHand_Touch_Back,
  RHand_Touch_Left,
  RHand_Touch_Right,
};

enum Fsr : uint8_t { LFoot_FL, LFoot_FR, LFoot_RL, LFoot_RR, RFoot_FL, RFoot_FR, RFoot_RL, RFoot_RR };

enum Side : uint8_t { Left, Right };

// The four Battery values in the order LoLA puts them on the wire. Public clients disagree
// (DESIGN.md §6): B-Human/HULKs/HTWK read [charge, status, current, temperature], nao_lola
// follows the documentation [charge, current, status, temperature]. One config value decides.
enum class BatteryOrder : uint8_t {
  ChargeStatusCurrentTemp,  // default
  ChargeCurrentStatusTemp,
};
// The config names of the orders (hal_nao's and naostack-lola-sim's battery_order).
inline const std::vector<std::pair<std::string, BatteryOrder>>& battery_order_names()
{
  static const std::vector<std::pair<std::string, BatteryOrder>> names = {{"charge,status,current,temperature",
                                                                           BatteryOrder::ChargeStatusCurrentTemp},
                                                                          {"charge,current,status,temperature",
                                                                           BatteryOrder::ChargeCurrentStatusTemp}};
  return names;
}
struct BatteryIndex {
  uint8_t charge, status, current, temperature;
};
constexpr BatteryIndex battery_index(BatteryOrder o)
{
  return o == BatteryOrder::ChargeStatusCurrentTemp ? BatteryIndex{0, 1, 2, 3} : BatteryIndex{0, 2, 1, 3};
}

// Sensor map keys.
namespace key {
inline constexpr std::string_view Position = "Position";
inline constexpr std::string_view Stiffness = "Stiffness";
inline constexpr std::string_view Temperature = "Temperature";
inline constexpr std::string_view Current = "Current";
inline constexpr std::string_view Status = "Status";
inline constexpr std::string_view Battery = "Battery";
inline constexpr std::string_view Accelerometer = "Accelerometer";
inline constexpr std::string_view Gyroscope = "Gyroscope";
inline constexpr std::string_view Angles = "Angles";
inline constexpr std::string_view Sonar = "Sonar";
inline constexpr std::string_view FSR = "FSR";
inline constexpr std::string_view Touch = "Touch";
inline constexpr std::string_view RobotConfig = "RobotConfig";
// Actuator-only keys (Position, Stiffness and Sonar are shared with the sensor map).
inline constexpr std::string_view Chest = "Chest";
inline constexpr std::string_view LEar = "LEar";
inline constexpr std::string_view REar = "REar";
inline constexpr std::string_view LEye = "LEye";
inline constexpr std::string_view REye = "REye";
inline constexpr std::string_view LFoot = "LFoot";
inline constexpr std::string_view RFoot = "RFoot";
inline constexpr std::string_view Skull = "Skull";
}  // namespace key

// Actuator LED array sizes (eyes: 8 R, then 8 G, then 8 B).
inline constexpr size_t kChestCount = 3;
inline constexpr size_t kEarCount = 10;
inline constexpr size_t kEyeCount = 24;
inline constexpr size_t kFootLedCount = 3;
inline constexpr size_t kSkullCount = 12;

}  // namespace naostack::lola
