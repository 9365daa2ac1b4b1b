// The LoLA codec (DESIGN.md §6): decode LoLA's msgpack sensor maps into a SensorFrame, encode
// actuator maps (full or partial). Plain C++ and msgpack-cxx, no DDS.
//
// Allocation: a SensorDecoder owns one msgpack zone, reused for every frame, whose first chunk
// is larger than anything the unpack limits let a frame ask for; strings are referenced in the
// input buffer, so decoding a good frame allocates nothing. Malformed input is reported by
// msgpack with an exception, which costs one allocation on that (counted) error path only.
// The encoder writes into a caller's fixed buffer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <msgpack.hpp>

#include "hal_nao/lola_layout.hpp"

namespace naostack::lola {

// A bounded string without heap storage (RobotConfig entries).
struct ShortString {
  static constexpr size_t kCapacity = 32;
  std::array<char, kCapacity + 1> chars{};
  uint8_t size = 0;
  std::string_view view() const { return {chars.data(), size}; }
  void assign(std::string_view s);  // truncates to kCapacity
};

// One decoded LoLA sensor frame, arrays in LoLA order (indexed by Joint, Touch, Fsr, Side).
struct SensorFrame {
  std::array<float, kJointCount> position_rad{};
  std::array<float, kJointCount> stiffness{};
  std::array<float, kJointCount> temperature_c{};
  std::array<float, kJointCount> current_a{};
  std::array<int32_t, kJointCount> status{};
  float battery_charge = 0.0f;
  float battery_status = 0.0f;
  float battery_current_a = 0.0f;
  float battery_temperature_c = 0.0f;
  std::array<float, 3> accelerometer_mps2{};
  std::array<float, 3> gyroscope_radps{};
  std::array<float, 2> angles_rad{};
  std::array<float, 2> sonar_m{};
  std::array<float, kFsrCount> fsr_kg{};
  std::array<float, kTouchCount> touch{};
  ShortString body_id, body_version, head_id, head_version;
};

enum class DecodeError : uint8_t {
  None,
  Incomplete,     // not an error yet: the bytes so far are the start of a valid object
  Malformed,      // not msgpack (parse error)
  LimitExceeded,  // msgpack asks for more than unpack_limit allows (hostile or corrupt header)
  NotAMap,        // top-level object is not a map
  MissingKey,     // a required sensor key is absent
  WrongSize,      // an array of the wrong length
  WrongType,      // a key or value of the wrong msgpack type
  kCount,
};
const char* to_string(DecodeError e);

struct DecodeResult {
  DecodeError error = DecodeError::None;
  size_t consumed = 0;    // bytes of the (complete) object, when error != Incomplete
  std::string_view key;   // the offending key (MissingKey, WrongSize, WrongType)
  uint32_t expected = 0;  // WrongSize: expected and received element counts
  uint32_t got = 0;
  bool ok() const { return error == DecodeError::None; }
};

// Counts every decode outcome by kind (the counted, named errors of the issue).
struct DecodeCounters {
  uint64_t frames = 0;
  std::array<uint64_t, static_cast<size_t>(DecodeError::kCount)> errors{};
  uint64_t total_errors() const;
};

// Writes a one-line description of a decode result into buf ("key 'Position': expected 25
// values, got 24"); returns buf.
const char* describe(const DecodeResult& r, char* buf, size_t size);

class SensorDecoder {
public:
  // Limits for untrusted input: a sensor map has 13 keys, arrays of at most 25 values and
  // strings of at most 32 bytes, nested two deep. Anything bigger is rejected before msgpack
  // allocates for it.
  static constexpr size_t kMaxMapEntries = 32;
  static constexpr size_t kMaxArray = 32;
  static constexpr size_t kMaxString = 64;

  explicit SensorDecoder(BatteryOrder battery_order = BatteryOrder::ChargeStatusCurrentTemp);

  // Decodes one msgpack object at the start of [data, data+size) into out. On Incomplete, out
  // is untouched and the caller should wait for more bytes. Counts the outcome. Never throws.
  DecodeResult decode(const uint8_t* data, size_t size, SensorFrame& out);

  BatteryOrder battery_order() const { return battery_order_; }
  const DecodeCounters& counters() const { return counters_; }

private:
  DecodeResult decode_object(const msgpack::object& obj, SensorFrame& out);
  BatteryOrder battery_order_;
  msgpack::zone zone_;
  msgpack::unpack_limit limit_;
  msgpack::v1::detail::context ctx_;  // kept: its stack vector is allocated once
  DecodeCounters counters_;
};

// Which keys an actuator map carries (bit mask).
enum ActuatorKey : uint32_t {
  kPosition = 1u << 0,
  kStiffness = 1u << 1,
  kChest = 1u << 2,
  kLEar = 1u << 3,
  kREar = 1u << 4,
  kLEye = 1u << 5,
  kREye = 1u << 6,
  kLFoot = 1u << 7,
  kRFoot = 1u << 8,
  kSkull = 1u << 9,
  kSonar = 1u << 10,
  kJoints = kPosition | kStiffness,
  kLeds = kChest | kLEar | kREar | kLEye | kREye | kLFoot | kRFoot | kSkull,
  kAllActuators = kJoints | kLeds | kSonar,
};

struct ActuatorCommand {
  std::array<float, kJointCount> position_rad{};
  std::array<float, kJointCount> stiffness{};
  std::array<float, kChestCount> chest{};
  std::array<float, kEarCount> l_ear{}, r_ear{};
  std::array<float, kEyeCount> l_eye{}, r_eye{};
  std::array<float, kFootLedCount> l_foot{}, r_foot{};
  std::array<float, kSkullCount> skull{};
  std::array<bool, 2> sonar_enable{true, true};
};

// Larger than the biggest actuator map (all keys: about 720 bytes).
inline constexpr size_t kMaxActuatorBytes = 1024;

// Encodes the keys in `keys` of cmd as one msgpack map (float32 values, booleans for Sonar)
// into buf. Returns the byte count, 0 when buf is too small. Allocates nothing.
size_t encode_actuators(const ActuatorCommand& cmd, uint32_t keys, uint8_t* buf, size_t size);

}  // namespace naostack::lola
