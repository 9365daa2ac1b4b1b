#include "sim/lola/lola_frames.hpp"

#include <cstring>

namespace naostack::lola_sim {

using namespace naostack::lola;

namespace {

// Always float32 (0xca) like LoLA: msgpack-cxx 4's pack_float writes integral values as ints.
void put_float32(msgpack::sbuffer& b, float x)
{
  uint32_t u;
  std::memcpy(&u, &x, 4);
  const char c[5] = {static_cast<char>(0xca), static_cast<char>(u >> 24), static_cast<char>(u >> 16),
                     static_cast<char>(u >> 8), static_cast<char>(u)};
  b.write(c, 5);
}

template <size_t N>
void pack_floats(msgpack::packer<msgpack::sbuffer>& pk, msgpack::sbuffer& buf, const char* key,
                 const std::array<float, N>& v)
{
  const uint32_t n = static_cast<uint32_t>(std::strlen(key));
  pk.pack_str(n);
  pk.pack_str_body(key, n);
  pk.pack_array(static_cast<uint32_t>(N));
  for (float x : v) put_float32(buf, x);
}

template <size_t N>
bool read_array(const msgpack::object& v, std::array<float, N>& out, std::string& err, const std::string& key)
{
  if (v.type != msgpack::type::ARRAY || v.via.array.size != N) {
    err = "actuator key '" + key + "': expected an array of " + std::to_string(N);
    return false;
  }
  std::array<float, N> tmp{};
  for (size_t i = 0; i < N; ++i) {
    const auto& e = v.via.array.ptr[i];
    if (e.type == msgpack::type::FLOAT32 || e.type == msgpack::type::FLOAT64) {
      tmp[i] = static_cast<float>(e.via.f64);
    } else if (e.type == msgpack::type::POSITIVE_INTEGER) {
      tmp[i] = static_cast<float>(e.via.u64);
    } else if (e.type == msgpack::type::NEGATIVE_INTEGER) {
      tmp[i] = static_cast<float>(e.via.i64);
    } else {
      err = "actuator key '" + key + "': element " + std::to_string(i) + " is not a number";
      return false;
    }
  }
  out = tmp;
  return true;
}

}  // namespace

void encode_sensor_frame(msgpack::sbuffer& frame, const SensorValues& sv, BatteryIndex bi, bool bad_map)
{
  frame.clear();
  msgpack::packer<msgpack::sbuffer> pk(frame);
  std::array<float, 4> battery{};
  battery[bi.charge] = sv.battery_charge;
  battery[bi.status] = sv.battery_status;
  battery[bi.current] = sv.battery_current_a;
  battery[bi.temperature] = sv.battery_temperature_c;
  pk.pack_map(13);
  pack_floats(pk, frame, "Stiffness", sv.stiffness);
  if (bad_map) {
    // A wrongly sized array: 24 positions.
    pk.pack_str(8);
    pk.pack_str_body("Position", 8);
    pk.pack_array(24);
    for (size_t i = 0; i < 24; ++i) put_float32(frame, sv.position_rad[i]);
  } else {
    pack_floats(pk, frame, "Position", sv.position_rad);
  }
  pack_floats(pk, frame, "Temperature", sv.temperature_c);
  pack_floats(pk, frame, "Current", sv.current_a);
  pack_floats(pk, frame, "Battery", battery);
  pack_floats(pk, frame, "Accelerometer", sv.accelerometer_mps2);
  pack_floats(pk, frame, "Gyroscope", sv.gyroscope_radps);
  pack_floats(pk, frame, "Angles", sv.angles_rad);
  pack_floats(pk, frame, "Sonar", sv.sonar_m);
  pack_floats(pk, frame, "FSR", sv.fsr_kg);
  pack_floats(pk, frame, "Touch", sv.touch);
  pk.pack_str(6);
  pk.pack_str_body("Status", 6);
  pk.pack_array(static_cast<uint32_t>(kJointCount));
  for (int32_t s : sv.status) pk.pack_int32(s);
  pk.pack_str(11);
  pk.pack_str_body("RobotConfig", 11);
  pk.pack_array(4);
  pk.pack(sv.body_id);
  pk.pack(sv.body_version);
  pk.pack(sv.head_id);
  pk.pack(sv.head_version);
}

std::string apply_actuator_map(const msgpack::object& o, JointState& j, ActuatorState& a)
{
  std::string err;
  for (uint32_t i = 0; i < o.via.map.size && err.empty(); ++i) {
    const auto& k = o.via.map.ptr[i].key;
    const auto& v = o.via.map.ptr[i].val;
    if (k.type != msgpack::type::STR) {
      err = "actuator map has a non-string key";
      break;
    }
    const std::string key(k.via.str.ptr, k.via.str.size);
    if (key == key::Position)
      read_array(v, j.commanded_position_rad, err, key);
    else if (key == key::Stiffness)
      read_array(v, j.stiffness, err, key);
    else if (key == key::Chest)
      read_array(v, a.chest, err, key);
    else if (key == key::LEar)
      read_array(v, a.l_ear, err, key);
    else if (key == key::REar)
      read_array(v, a.r_ear, err, key);
    else if (key == key::LEye)
      read_array(v, a.l_eye, err, key);
    else if (key == key::REye)
      read_array(v, a.r_eye, err, key);
    else if (key == key::LFoot)
      read_array(v, a.l_foot, err, key);
    else if (key == key::RFoot)
      read_array(v, a.r_foot, err, key);
    else if (key == key::Skull)
      read_array(v, a.skull, err, key);
    else if (key == key::Sonar) {
      if (v.type != msgpack::type::ARRAY || v.via.array.size != 2) {
        err = "actuator key 'Sonar': expected an array of 2";
      } else {
        for (size_t s = 0; s < 2; ++s) {
          const auto& e = v.via.array.ptr[s];
          if (e.type != msgpack::type::BOOLEAN)
            err = "actuator key 'Sonar': expected booleans";
          else
            a.sonar_enable[s] = e.via.boolean;
        }
      }
    } else {
      err = "unknown actuator key '" + key + "'";
    }
  }
  return err;
}

}  // namespace naostack::lola_sim
