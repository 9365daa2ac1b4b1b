// Hand-built LoLA bytes for tests: a minimal msgpack writer of our own (not the codec under
// test, not msgpack-cxx), emitting exactly the formats LoLA uses: fixmap, fixstr, fixarray /
// array16, float32 (0xca, big-endian), positive fixint.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace lola_bytes {

struct Writer {
  std::vector<uint8_t> b;
  void map(uint32_t n)
  {
    if (n < 16)
      b.push_back(static_cast<uint8_t>(0x80 | n));
    else {
      b.push_back(0xde);
      b.push_back(static_cast<uint8_t>(n >> 8));
      b.push_back(static_cast<uint8_t>(n));
    }
  }
  void array(uint32_t n)
  {
    if (n < 16)
      b.push_back(static_cast<uint8_t>(0x90 | n));
    else {
      b.push_back(0xdc);
      b.push_back(static_cast<uint8_t>(n >> 8));
      b.push_back(static_cast<uint8_t>(n));
    }
  }
  void str(const std::string& s)
  {
    b.push_back(static_cast<uint8_t>(0xa0 | s.size()));  // fixstr: up to 31 bytes
    b.insert(b.end(), s.begin(), s.end());
  }
  void f32(float v)
  {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    b.push_back(0xca);
    for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<uint8_t>(u >> s));
  }
  void uint(uint8_t v) { b.push_back(v & 0x7f); }  // positive fixint
  void floats(const std::string& key, size_t n, float base)
  {
    str(key);
    array(static_cast<uint32_t>(n));
    for (size_t i = 0; i < n; ++i) f32(base + static_cast<float>(i));
  }
};

// Which sensor keys to write, and how to damage the frame.
struct FrameSpec {
  bool skip_position = false;
  size_t position_count = 25;
  bool reverse_order = false;    // keys in a different order than LoLA's
  bool unknown_key = false;      // an extra key LoLA might add one day
  bool string_in_touch = false;  // a wrong type inside an array
};

// Values: array "Position" holds 0.0, 1.0, ...; Stiffness 100.0 + i; Temperature 200 + i;
// Current 300 + i; Battery [0.5 (charge), 2 (2nd), 3 (3rd), 40 (temperature)]; Accelerometer
// 10+i; Gyroscope 20+i; Angles 30+i; Sonar 0.4, 1.4; FSR 50+i; Touch 60+i; Status i % 4.
inline std::vector<uint8_t> sensor_frame(const FrameSpec& spec = {})
{
  Writer w;
  std::vector<int> keys;
  for (int k = 0; k < 13; ++k) {
    if (k == 1 && spec.skip_position) continue;
    keys.push_back(k);
  }
  if (spec.unknown_key) keys.push_back(99);
  if (spec.reverse_order) std::vector<int>(keys.rbegin(), keys.rend()).swap(keys);
  w.map(static_cast<uint32_t>(keys.size()));
  for (int k : keys) {
    switch (k) {
      case 0:
        w.floats("Stiffness", 25, 100.0f);
        break;
      case 1:
        w.floats("Position", spec.position_count, 0.0f);
        break;
      case 2:
        w.floats("Temperature", 25, 200.0f);
        break;
      case 3:
        w.floats("Current", 25, 300.0f);
        break;
      case 4:
        w.str("Battery");
        w.array(4);
        w.f32(0.5f);
        w.f32(2.0f);
        w.f32(3.0f);
        w.f32(40.0f);
        break;
      case 5:
        w.floats("Accelerometer", 3, 10.0f);
        break;
      case 6:
        w.floats("Gyroscope", 3, 20.0f);
        break;
      case 7:
        w.floats("Angles", 2, 30.0f);
        break;
      case 8:
        w.str("Sonar");
        w.array(2);
        w.f32(0.4f);
        w.f32(1.4f);
        break;
      case 9:
        w.floats("FSR", 8, 50.0f);
        break;
      case 10:
        if (spec.string_in_touch) {
          w.str("Touch");
          w.array(14);
          for (int i = 0; i < 13; ++i) w.f32(60.0f + static_cast<float>(i));
          w.str("x");
        } else {
          w.floats("Touch", 14, 60.0f);
        }
        break;
      case 11:
        w.str("Status");
        w.array(25);
        for (uint8_t i = 0; i < 25; ++i) w.uint(i % 4);
        break;
      case 12:
        w.str("RobotConfig");
        w.array(4);
        w.str("P0000074A05S94F00014");
        w.str("6.0.0");
        w.str("P0000073A07S94F00049");
        w.str("6.0.0");
        break;
      case 99:
        w.floats("FutureSensor", 3, 0.0f);
        break;
    }
  }
  return w.b;
}

}  // namespace lola_bytes
