#include "hal_nao/lola_codec.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace naostack::lola {

void ShortString::assign(std::string_view s)
{
  size = static_cast<uint8_t>(s.size() < kCapacity ? s.size() : kCapacity);
  std::memcpy(chars.data(), s.data(), size);
  chars[size] = '\0';
}

const char* to_string(DecodeError e)
{
  switch (e) {
    case DecodeError::None:
      return "ok";
    case DecodeError::Incomplete:
      return "incomplete";
    case DecodeError::Malformed:
      return "malformed msgpack";
    case DecodeError::LimitExceeded:
      return "msgpack limit exceeded";
    case DecodeError::NotAMap:
      return "not a map";
    case DecodeError::MissingKey:
      return "missing key";
    case DecodeError::WrongSize:
      return "wrong array size";
    case DecodeError::WrongType:
      return "wrong type";
    case DecodeError::kCount:
      break;
  }
  return "?";
}

uint64_t DecodeCounters::total_errors() const
{
  uint64_t n = 0;
  for (size_t i = 0; i < errors.size(); ++i) {
    if (i != static_cast<size_t>(DecodeError::None) && i != static_cast<size_t>(DecodeError::Incomplete))
      n += errors[i];
  }
  return n;
}

const char* describe(const DecodeResult& r, char* buf, size_t size)
{
  const int k = static_cast<int>(r.key.size());
  switch (r.error) {
    case DecodeError::MissingKey:
      std::snprintf(buf, size, "sensor frame: missing key '%.*s'", k, r.key.data());
      break;
    case DecodeError::WrongSize:
      std::snprintf(buf, size, "sensor frame: key '%.*s': expected %u values, got %u", k, r.key.data(), r.expected,
                    r.got);
      break;
    case DecodeError::WrongType:
      std::snprintf(buf, size, "sensor frame: key '%.*s': wrong msgpack type", k, r.key.data());
      break;
    default:
      std::snprintf(buf, size, "sensor frame: %s", to_string(r.error));
  }
  return buf;
}

namespace {

// Strings up to the limit stay in the caller's buffer (no copy, no allocation); longer ones go
// msgpack's copy path, which checks unpack_limit's str() and rejects them.
bool reference_short(msgpack::type::object_type, std::size_t size, void*)
{
  return size <= SensorDecoder::kMaxString;
}

// The zone's first chunk holds the largest object the limits admit: a map of kMaxMapEntries
// pairs whose values are arrays of kMaxArray objects (about 17 KiB), so it never grows.
constexpr size_t kZoneChunk = 64 * 1024;

DecodeResult fail(DecodeError e, std::string_view key = {}, uint32_t expected = 0, uint32_t got = 0)
{
  DecodeResult r;
  r.error = e;
  r.key = key;
  r.expected = expected;
  r.got = got;
  return r;
}

bool to_float(const msgpack::object& o, float& v)
{
  switch (o.type) {
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      v = static_cast<float>(o.via.f64);
      return true;
    case msgpack::type::POSITIVE_INTEGER:
      v = static_cast<float>(o.via.u64);
      return true;
    case msgpack::type::NEGATIVE_INTEGER:
      v = static_cast<float>(o.via.i64);
      return true;
    default:
      return false;
  }
}

bool to_int(const msgpack::object& o, int32_t& v)
{
  switch (o.type) {
    case msgpack::type::POSITIVE_INTEGER:
      if (o.via.u64 > 0x7fffffffull) return false;
      v = static_cast<int32_t>(o.via.u64);
      return true;
    case msgpack::type::NEGATIVE_INTEGER:
      if (o.via.i64 < -0x7fffffffll) return false;
      v = static_cast<int32_t>(o.via.i64);
      return true;
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      if (!std::isfinite(o.via.f64) || std::fabs(o.via.f64) > 2.0e9) return false;
      v = static_cast<int32_t>(o.via.f64);
      return true;
    default:
      return false;
  }
}

template <size_t N> DecodeResult read_floats(std::string_view key, const msgpack::object& o, std::array<float, N>& out)
{
  if (o.type != msgpack::type::ARRAY) return fail(DecodeError::WrongType, key);
  if (o.via.array.size != N) return fail(DecodeError::WrongSize, key, static_cast<uint32_t>(N), o.via.array.size);
  for (size_t i = 0; i < N; ++i) {
    if (!to_float(o.via.array.ptr[i], out[i])) return fail(DecodeError::WrongType, key);
  }
  return {};
}

}  // namespace

SensorDecoder::SensorDecoder(BatteryOrder battery_order)
    : battery_order_(battery_order), zone_(kZoneChunk),
      limit_(kMaxArray, kMaxMapEntries, kMaxString, /*bin*/ 0, /*ext*/ 0,
             /*depth: map > array; msgpack counts the top level too*/ 2),
      ctx_(&reference_short, nullptr, limit_)
{}

DecodeResult SensorDecoder::decode(const uint8_t* data, size_t size, SensorFrame& out)
{
  // msgpack::unpack constructs a parser context (a std::vector stack) on every call; one
  // context kept for the decoder's lifetime makes the good path allocation-free. This is
  // msgpack::v1::detail::unpack_imp with that context hoisted out.
  static_assert(MSGPACK_VERSION_MAJOR == 4, "SensorDecoder mirrors msgpack-cxx 4's unpack_imp");
  DecodeResult r;
  if (size == 0) {
    r.error = DecodeError::Incomplete;
    return r;
  }
  zone_.clear();
  msgpack::object obj;
  size_t off = 0;
  int e = 0;
  try {
    ctx_.init();
    ctx_.user().set_zone(zone_);
    ctx_.user().set_referenced(false);
    e = ctx_.execute(reinterpret_cast<const char*>(data), size, off);
  } catch (const msgpack::size_overflow&) {
    r.error = DecodeError::LimitExceeded;
  } catch (const std::exception&) {
    r.error = DecodeError::Malformed;
  }
  if (r.error == DecodeError::None) {
    if (e < 0) {
      r.error = DecodeError::Malformed;
    } else if (e == 0) {
      r.error = DecodeError::Incomplete;
      return r;  // not counted: the caller waits for the rest
    } else {
      obj = ctx_.data();
      r = decode_object(obj, out);
      r.consumed = off;
    }
  }
  if (r.error == DecodeError::None) {
    ++counters_.frames;
  }
  ++counters_.errors[static_cast<size_t>(r.error)];
  return r;
}

DecodeResult SensorDecoder::decode_object(const msgpack::object& obj, SensorFrame& out)
{
  if (obj.type != msgpack::type::MAP) return fail(DecodeError::NotAMap);
  enum Seen : uint32_t {
    sPosition = 1 << 0,
    sStiffness = 1 << 1,
    sTemperature = 1 << 2,
    sCurrent = 1 << 3,
    sStatus = 1 << 4,
    sBattery = 1 << 5,
    sAccelerometer = 1 << 6,
    sGyroscope = 1 << 7,
    sAngles = 1 << 8,
    sSonar = 1 << 9,
    sFSR = 1 << 10,
    sTouch = 1 << 11,
    sRobotConfig = 1 << 12,
    sAll = (1 << 13) - 1,
  };
  // Decode into a scratch frame so a rejected frame leaves `out` as it was.
  SensorFrame f;
  uint32_t seen = 0;
  std::array<float, kBatteryCount> battery{};
  const auto& map = obj.via.map;
  for (uint32_t i = 0; i < map.size; ++i) {
    const auto& k = map.ptr[i].key;
    const auto& v = map.ptr[i].val;
    if (k.type != msgpack::type::STR) return fail(DecodeError::WrongType, "<non-string key>");
    const std::string_view key(k.via.str.ptr, k.via.str.size);
    DecodeResult r;
    if (key == key::Position) {
      r = read_floats(key::Position, v, f.position_rad), seen |= sPosition;
    } else if (key == key::Stiffness) {
      r = read_floats(key::Stiffness, v, f.stiffness), seen |= sStiffness;
    } else if (key == key::Temperature) {
      r = read_floats(key::Temperature, v, f.temperature_c), seen |= sTemperature;
    } else if (key == key::Current) {
      r = read_floats(key::Current, v, f.current_a), seen |= sCurrent;
    } else if (key == key::Status) {
      seen |= sStatus;
      if (v.type != msgpack::type::ARRAY) return fail(DecodeError::WrongType, key::Status);
      if (v.via.array.size != kJointCount)
        return fail(DecodeError::WrongSize, key::Status, static_cast<uint32_t>(kJointCount), v.via.array.size);
      for (size_t j = 0; j < kJointCount; ++j) {
        if (!to_int(v.via.array.ptr[j], f.status[j])) return fail(DecodeError::WrongType, key::Status);
      }
    } else if (key == key::Battery) {
      r = read_floats(key::Battery, v, battery), seen |= sBattery;
    } else if (key == key::Accelerometer) {
      r = read_floats(key::Accelerometer, v, f.accelerometer_mps2), seen |= sAccelerometer;
    } else if (key == key::Gyroscope) {
      r = read_floats(key::Gyroscope, v, f.gyroscope_radps), seen |= sGyroscope;
    } else if (key == key::Angles) {
      r = read_floats(key::Angles, v, f.angles_rad), seen |= sAngles;
    } else if (key == key::Sonar) {
      r = read_floats(key::Sonar, v, f.sonar_m), seen |= sSonar;
    } else if (key == key::FSR) {
      r = read_floats(key::FSR, v, f.fsr_kg), seen |= sFSR;
    } else if (key == key::Touch) {
      r = read_floats(key::Touch, v, f.touch), seen |= sTouch;
    } else if (key == key::RobotConfig) {
      seen |= sRobotConfig;
      if (v.type != msgpack::type::ARRAY) return fail(DecodeError::WrongType, key::RobotConfig);
      if (v.via.array.size != 4) return fail(DecodeError::WrongSize, key::RobotConfig, 4, v.via.array.size);
      ShortString* dst[4] = {&f.body_id, &f.body_version, &f.head_id, &f.head_version};
      for (size_t j = 0; j < 4; ++j) {
        const auto& s = v.via.array.ptr[j];
        if (s.type != msgpack::type::STR) return fail(DecodeError::WrongType, key::RobotConfig);
        dst[j]->assign({s.via.str.ptr, s.via.str.size});
      }
    }
    // Unknown keys are ignored: LoLA may grow.
    if (!r.ok()) return r;
  }
  if (seen != sAll) {
    static constexpr std::string_view names[] = {key::Position,   key::Stiffness, key::Temperature,   key::Current,
                                                 key::Status,     key::Battery,   key::Accelerometer, key::Gyroscope,
                                                 key::Angles,     key::Sonar,     key::FSR,           key::Touch,
                                                 key::RobotConfig};
    for (uint32_t b = 0; b < 13; ++b) {
      if (!(seen & (1u << b))) return fail(DecodeError::MissingKey, names[b]);
    }
  }
  const BatteryIndex bi = battery_index(battery_order_);
  f.battery_charge = battery[bi.charge];
  f.battery_status = battery[bi.status];
  f.battery_current_a = battery[bi.current];
  f.battery_temperature_c = battery[bi.temperature];
  out = f;
  return {};
}

namespace {

// A msgpack output stream over a fixed buffer: no allocation, overflow remembered.
struct FixedWriter {
  uint8_t* buf;
  size_t cap;
  size_t len = 0;
  bool overflow = false;
  void write(const char* p, size_t n)
  {
    if (overflow || len + n > cap) {
      overflow = true;
      return;
    }
    std::memcpy(buf + len, p, n);
    len += n;
  }
};

// Always float32 (0xca), as LoLA sends and expects: msgpack-cxx 4's pack_float would write
// integral values such as 0.0 as integers.
void put_float32(FixedWriter& w, float x)
{
  uint32_t u;
  std::memcpy(&u, &x, 4);
  const char b[5] = {static_cast<char>(0xca), static_cast<char>(u >> 24), static_cast<char>(u >> 16),
                     static_cast<char>(u >> 8), static_cast<char>(u)};
  w.write(b, 5);
}

template <size_t N>
void pack_floats(msgpack::packer<FixedWriter>& pk, FixedWriter& w, std::string_view key, const std::array<float, N>& v)
{
  pk.pack_str(static_cast<uint32_t>(key.size()));
  pk.pack_str_body(key.data(), static_cast<uint32_t>(key.size()));
  pk.pack_array(static_cast<uint32_t>(N));
  for (float x : v) put_float32(w, x);
}

}  // namespace

size_t encode_actuators(const ActuatorCommand& cmd, uint32_t keys, uint8_t* buf, size_t size)
{
  FixedWriter w{buf, size};
  msgpack::packer<FixedWriter> pk(w);
  keys &= kAllActuators;
  pk.pack_map(static_cast<uint32_t>(__builtin_popcount(keys)));
  if (keys & kPosition) pack_floats(pk, w, key::Position, cmd.position_rad);
  if (keys & kStiffness) pack_floats(pk, w, key::Stiffness, cmd.stiffness);
  if (keys & kChest) pack_floats(pk, w, key::Chest, cmd.chest);
  if (keys & kLEar) pack_floats(pk, w, key::LEar, cmd.l_ear);
  if (keys & kREar) pack_floats(pk, w, key::REar, cmd.r_ear);
  if (keys & kLEye) pack_floats(pk, w, key::LEye, cmd.l_eye);
  if (keys & kREye) pack_floats(pk, w, key::REye, cmd.r_eye);
  if (keys & kLFoot) pack_floats(pk, w, key::LFoot, cmd.l_foot);
  if (keys & kRFoot) pack_floats(pk, w, key::RFoot, cmd.r_foot);
  if (keys & kSkull) pack_floats(pk, w, key::Skull, cmd.skull);
  if (keys & kSonar) {
    pk.pack_str(static_cast<uint32_t>(key::Sonar.size()));
    pk.pack_str_body(key::Sonar.data(), static_cast<uint32_t>(key::Sonar.size()));
    pk.pack_array(2);
    for (bool b : cmd.sonar_enable) {
      if (b)
        pk.pack_true();
      else
        pk.pack_false();
    }
  }
  return w.overflow ? 0 : w.len;
}

}  // namespace naostack::lola
