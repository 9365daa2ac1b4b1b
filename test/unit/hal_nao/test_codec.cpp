#include <gtest/gtest.h>

#include <cstring>

#include "hal_nao/lola_codec.hpp"
#include "lola_bytes.hpp"

using namespace naostack::lola;

namespace {

DecodeResult decode(SensorDecoder& d, const std::vector<uint8_t>& b, SensorFrame& f)
{
  return d.decode(b.data(), b.size(), f);
}

}  // namespace

TEST(LolaCodec, HandBuiltFrameIsExactly896BytesLikeLoLA)
{
  EXPECT_EQ(lola_bytes::sensor_frame().size(), kSensorFrameBytes);
}

TEST(LolaCodec, DecodesEveryFieldOfAHandBuiltFrame)
{
  SensorDecoder d;
  SensorFrame f;
  const auto bytes = lola_bytes::sensor_frame();
  const auto r = decode(d, bytes, f);
  ASSERT_TRUE(r.ok()) << to_string(r.error) << " " << r.key;
  EXPECT_EQ(r.consumed, bytes.size());
  EXPECT_FLOAT_EQ(f.position_rad[HeadYaw], 0.0f);
  EXPECT_FLOAT_EQ(f.position_rad[RHand], 24.0f);
  EXPECT_FLOAT_EQ(f.stiffness[LKneePitch], 110.0f);
  EXPECT_FLOAT_EQ(f.temperature_c[RAnkleRoll], 217.0f);
  EXPECT_FLOAT_EQ(f.current_a[HeadPitch], 301.0f);
  EXPECT_EQ(f.status[3], 3);
  EXPECT_EQ(f.status[4], 0);
  EXPECT_FLOAT_EQ(f.accelerometer_mps2[2], 12.0f);
  EXPECT_FLOAT_EQ(f.gyroscope_radps[0], 20.0f);
  EXPECT_FLOAT_EQ(f.angles_rad[1], 31.0f);
  EXPECT_FLOAT_EQ(f.sonar_m[Left], 0.4f);
  EXPECT_FLOAT_EQ(f.sonar_m[Right], 1.4f);
  EXPECT_FLOAT_EQ(f.fsr_kg[RFoot_RR], 57.0f);
  EXPECT_FLOAT_EQ(f.touch[RHand_Touch_Right], 73.0f);
  EXPECT_EQ(f.body_id.view(), "P0000074A05S94F00014");
  EXPECT_EQ(f.head_version.view(), "6.0.0");
  EXPECT_EQ(d.counters().frames, 1u);
  EXPECT_EQ(d.counters().total_errors(), 0u);
}

TEST(LolaCodec, BatteryOrderComesFromConfig)
{
  const auto bytes = lola_bytes::sensor_frame();  // Battery [0.5, 2, 3, 40]
  SensorFrame f;
  SensorDecoder bhuman(BatteryOrder::ChargeStatusCurrentTemp);
  ASSERT_TRUE(decode(bhuman, bytes, f).ok());
  EXPECT_FLOAT_EQ(f.battery_charge, 0.5f);
  EXPECT_FLOAT_EQ(f.battery_status, 2.0f);
  EXPECT_FLOAT_EQ(f.battery_current_a, 3.0f);
  EXPECT_FLOAT_EQ(f.battery_temperature_c, 40.0f);
  SensorDecoder doc(BatteryOrder::ChargeCurrentStatusTemp);
  ASSERT_TRUE(decode(doc, bytes, f).ok());
  EXPECT_FLOAT_EQ(f.battery_current_a, 2.0f);
  EXPECT_FLOAT_EQ(f.battery_status, 3.0f);
}

TEST(LolaCodec, KeysInAnyOrderAndUnknownKeysIgnored)
{
  lola_bytes::FrameSpec spec;
  spec.reverse_order = true;
  spec.unknown_key = true;
  SensorDecoder d;
  SensorFrame f;
  const auto r = decode(d, lola_bytes::sensor_frame(spec), f);
  ASSERT_TRUE(r.ok()) << to_string(r.error);
  EXPECT_FLOAT_EQ(f.position_rad[RHand], 24.0f);
  EXPECT_FLOAT_EQ(f.touch[0], 60.0f);
}

TEST(LolaCodec, MissingKeyIsANamedCountedError)
{
  lola_bytes::FrameSpec spec;
  spec.skip_position = true;
  SensorDecoder d;
  SensorFrame f;
  f.position_rad[0] = 42.0f;
  const auto r = decode(d, lola_bytes::sensor_frame(spec), f);
  EXPECT_EQ(r.error, DecodeError::MissingKey);
  EXPECT_EQ(r.key, "Position");
  EXPECT_FLOAT_EQ(f.position_rad[0], 42.0f) << "a rejected frame leaves the output untouched";
  EXPECT_EQ(d.counters().errors[static_cast<size_t>(DecodeError::MissingKey)], 1u);
  EXPECT_EQ(d.counters().total_errors(), 1u);
  char msg[128];
  EXPECT_STREQ(describe(r, msg, sizeof(msg)), "sensor frame: missing key 'Position'");
}

TEST(LolaCodec, WronglySizedArrayIsRejectedWithSizes)
{
  lola_bytes::FrameSpec spec;
  spec.position_count = 24;
  SensorDecoder d;
  SensorFrame f;
  const auto r = decode(d, lola_bytes::sensor_frame(spec), f);
  EXPECT_EQ(r.error, DecodeError::WrongSize);
  EXPECT_EQ(r.key, "Position");
  EXPECT_EQ(r.expected, 25u);
  EXPECT_EQ(r.got, 24u);
  char msg[128];
  EXPECT_STREQ(describe(r, msg, sizeof(msg)), "sensor frame: key 'Position': expected 25 values, got 24");
}

TEST(LolaCodec, WrongTypeInsideAnArrayIsRejected)
{
  lola_bytes::FrameSpec spec;
  spec.string_in_touch = true;
  SensorDecoder d;
  SensorFrame f;
  const auto r = decode(d, lola_bytes::sensor_frame(spec), f);
  EXPECT_EQ(r.error, DecodeError::WrongType);
  EXPECT_EQ(r.key, "Touch");
}

TEST(LolaCodec, TruncatedFrameIsIncompleteUntilTheRestArrives)
{
  const auto bytes = lola_bytes::sensor_frame();
  SensorDecoder d;
  SensorFrame f;
  for (size_t n : {size_t{1}, size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_EQ(d.decode(bytes.data(), n, f).error, DecodeError::Incomplete) << n;
  }
  EXPECT_EQ(d.counters().total_errors(), 0u) << "incomplete is not an error by itself";
  EXPECT_TRUE(d.decode(bytes.data(), bytes.size(), f).ok());
}

TEST(LolaCodec, TwoFramesInOneBufferAreDecodedOneByOne)
{
  auto bytes = lola_bytes::sensor_frame();
  const size_t one = bytes.size();
  const auto second = lola_bytes::sensor_frame();
  bytes.insert(bytes.end(), second.begin(), second.end());
  SensorDecoder d;
  SensorFrame f;
  const auto r = decode(d, bytes, f);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.consumed, one);
  EXPECT_TRUE(d.decode(bytes.data() + one, bytes.size() - one, f).ok());
}

TEST(LolaCodec, GarbageIsMalformed)
{
  const std::vector<uint8_t> garbage(kSensorFrameBytes, 0xc1);  // 0xc1: never used by msgpack
  SensorDecoder d;
  SensorFrame f;
  EXPECT_EQ(decode(d, garbage, f).error, DecodeError::Malformed);
  EXPECT_EQ(d.counters().errors[static_cast<size_t>(DecodeError::Malformed)], 1u);
}

TEST(LolaCodec, NotAMapIsRejected)
{
  lola_bytes::Writer w;
  w.array(2);
  w.f32(1.0f);
  w.f32(2.0f);
  SensorDecoder d;
  SensorFrame f;
  EXPECT_EQ(decode(d, w.b, f).error, DecodeError::NotAMap);
}

TEST(LolaCodec, HostileSizesHitTheUnpackLimitBeforeAllocating)
{
  SensorDecoder d;
  SensorFrame f;
  // array32 header claiming 2^32-1 elements: without unpack_limit msgpack reserves for it.
  const std::vector<uint8_t> huge_array = {0x81, 0xa8, 'P',  'o',  's',  'i',  't', 'i',
                                           'o',  'n',  0xdd, 0xff, 0xff, 0xff, 0xff};
  EXPECT_EQ(decode(d, huge_array, f).error, DecodeError::LimitExceeded);
  const std::vector<uint8_t> huge_map = {0xdf, 0x7f, 0xff, 0xff, 0xff};
  EXPECT_EQ(decode(d, huge_map, f).error, DecodeError::LimitExceeded);
  // A string longer than the limit (64): strings are referenced in the input, so msgpack checks
  // the limit once the body is there.
  std::vector<uint8_t> long_str = {0x81, 0xd9, 100};
  long_str.resize(long_str.size() + 100, 'a');
  long_str.push_back(0x01);
  EXPECT_EQ(decode(d, long_str, f).error, DecodeError::LimitExceeded);
  // Arrays nested in arrays: LoLA never nests deeper than map > array.
  const std::vector<uint8_t> deep = {0x81, 0xa1, 'x', 0x91, 0x91, 0x01};
  EXPECT_EQ(decode(d, deep, f).error, DecodeError::LimitExceeded);
  // The decoder is still usable afterwards.
  EXPECT_TRUE(decode(d, lola_bytes::sensor_frame(), f).ok());
}

// ---- encoder: checked by reading the bytes back by hand ----

namespace {

struct Reader {
  const uint8_t* p;
  size_t n;
  size_t i = 0;
  uint8_t u8() { return i < n ? p[i++] : 0xff; }
  uint32_t map()
  {
    const uint8_t b = u8();
    if ((b & 0xf0) == 0x80) return b & 0x0f;
    if (b == 0xde) {
      uint32_t v = u8();
      return (v << 8) | u8();
    }
    ADD_FAILURE() << "not a map";
    return 0;
  }
  uint32_t array()
  {
    const uint8_t b = u8();
    if ((b & 0xf0) == 0x90) return b & 0x0f;
    if (b == 0xdc) {
      uint32_t v = u8();
      return (v << 8) | u8();
    }
    ADD_FAILURE() << "not an array: " << int(b);
    return 0;
  }
  std::string str()
  {
    const uint8_t b = u8();
    EXPECT_EQ(b & 0xe0, 0xa0);
    const size_t len = b & 0x1f;
    std::string s(reinterpret_cast<const char*>(p + i), len);
    i += len;
    return s;
  }
  float f32()
  {
    EXPECT_EQ(u8(), 0xca);
    uint32_t u = 0;
    for (int k = 0; k < 4; ++k) u = (u << 8) | u8();
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  }
};

}  // namespace

TEST(LolaCodec, EncodesAFullActuatorMap)
{
  ActuatorCommand c;
  for (size_t i = 0; i < kJointCount; ++i) {
    c.position_rad[i] = 0.01f * static_cast<float>(i);
    c.stiffness[i] = 0.5f;
  }
  c.l_eye[0] = 1.0f;
  c.sonar_enable = {true, false};
  std::array<uint8_t, kMaxActuatorBytes> buf{};
  const size_t n = encode_actuators(c, kAllActuators, buf.data(), buf.size());
  ASSERT_GT(n, 0u);
  Reader r{buf.data(), n};
  ASSERT_EQ(r.map(), 11u);
  std::map<std::string, std::vector<float>> got;
  std::vector<bool> sonar;
  for (int k = 0; k < 11; ++k) {
    const std::string key = r.str();
    const uint32_t len = r.array();
    if (key == "Sonar") {
      for (uint32_t j = 0; j < len; ++j) sonar.push_back(r.u8() == 0xc3);
    } else {
      for (uint32_t j = 0; j < len; ++j) got[key].push_back(r.f32());
    }
  }
  EXPECT_EQ(r.i, n) << "nothing after the map";
  EXPECT_EQ(got["Position"].size(), 25u);
  EXPECT_FLOAT_EQ(got["Position"][24], 0.24f);
  EXPECT_FLOAT_EQ(got["Stiffness"][3], 0.5f);
  EXPECT_EQ(got["Chest"].size(), 3u);
  EXPECT_EQ(got["LEar"].size(), 10u);
  EXPECT_EQ(got["REye"].size(), 24u);
  EXPECT_FLOAT_EQ(got["LEye"][0], 1.0f);
  EXPECT_EQ(got["Skull"].size(), 12u);
  EXPECT_EQ(got["LFoot"].size(), 3u);
  EXPECT_EQ(sonar, (std::vector<bool>{true, false}));
}

TEST(LolaCodec, EncodesAPartialMap)
{
  ActuatorCommand c;
  c.stiffness.fill(0.25f);
  std::array<uint8_t, kMaxActuatorBytes> buf{};
  const size_t n = encode_actuators(c, kStiffness, buf.data(), buf.size());
  Reader r{buf.data(), n};
  ASSERT_EQ(r.map(), 1u);
  EXPECT_EQ(r.str(), "Stiffness");
  ASSERT_EQ(r.array(), 25u);
  for (int i = 0; i < 25; ++i) EXPECT_FLOAT_EQ(r.f32(), 0.25f);
  EXPECT_EQ(r.i, n);
}

TEST(LolaCodec, EncoderReportsATooSmallBuffer)
{
  ActuatorCommand c;
  std::array<uint8_t, 64> small{};
  EXPECT_EQ(encode_actuators(c, kAllActuators, small.data(), small.size()), 0u);
}
