// Unit tests of the health library (services/health/health.hpp): falls, the system files and the config hash. No DDS, real files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test/unit/health/health_test_support.hpp"

using namespace naostack::health;
using namespace naostack::health::test;
#include "test/support/process.hpp"

using naostack::test::TempDir;

namespace {

// config/health.yaml's system.* (the node reads them under that prefix).
SystemPaths system_paths()
{
  static const auto table = naostack::runtime::ParamTable<SystemPaths>().nested(
      "system.", [](SystemPaths& s) -> SystemPaths& { return s; }, system_table());
  return table.read(naostack::runtime::Params::load(naostack::runtime::config_dir() / "health.yaml"));
}

}  // namespace

TEST(FallDetector, CountsOneFallPerLyingPhaseAfterTheHoldTime)
{
  FallDetector d(config().fall);  // config/health.yaml: lying beyond 0.8 rad for 0.3 s, up below 0.35 rad
  uint64_t t = 0;
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(d.update(0.1f, 0.05f, t += 12 * kMs));
  // Tilted for 0.2 s: not yet a fall (a lean while kicking).
  for (int i = 0; i < 16; ++i) EXPECT_FALSE(d.update(0.0f, 1.2f, t += 12 * kMs));
  EXPECT_EQ(d.falls(), 0u);
  bool counted = false;
  for (int i = 0; i < 20; ++i) counted |= d.update(0.0f, 1.5f, t += 12 * kMs);
  EXPECT_TRUE(counted);
  EXPECT_TRUE(d.fallen());
  EXPECT_EQ(d.falls(), 1u);
  // Still lying, and half-way up (between the thresholds): no second count.
  for (int i = 0; i < 100; ++i) d.update(-1.4f, 0.0f, t += 12 * kMs);
  for (int i = 0; i < 100; ++i) d.update(0.5f, 0.0f, t += 12 * kMs);
  EXPECT_EQ(d.falls(), 1u);
  EXPECT_TRUE(d.fallen());
  // Up again, then falls sideways: second fall.
  d.update(0.1f, 0.1f, t += 12 * kMs);
  EXPECT_FALSE(d.fallen());
  for (int i = 0; i < 40; ++i) d.update(-1.3f, 0.0f, t += 12 * kMs);
  EXPECT_EQ(d.falls(), 2u);
}

TEST(FallDetector, IgnoresNaNAngles)
{
  FallDetector d(config().fall);
  uint64_t t = 0;
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(d.update(NAN, 1.5f, t += 12 * kMs));
  EXPECT_EQ(d.falls(), 0u);
  EXPECT_FALSE(d.fallen());
}

TEST(SystemParsers, ReadKernelFormats)
{
  EXPECT_FLOAT_EQ(parse_thermal("48250\n", 0.001), 48.25f);
  EXPECT_TRUE(std::isnan(parse_thermal("hot\n", 0.001)));
  EXPECT_TRUE(std::isnan(parse_thermal("", 0.001)));
  EXPECT_TRUE(std::isnan(parse_thermal("48250 x", 0.001)));
  EXPECT_FLOAT_EQ(parse_loadavg("1.25 0.80 0.50 2/345 6789\n"), 1.25f);
  EXPECT_TRUE(std::isnan(parse_loadavg("nan nan")));
  float used = 0, total = 0;
  ASSERT_TRUE(
      parse_meminfo("MemTotal:        4096000 kB\nMemFree:  100 kB\nMemAvailable:    1024000 kB\n", used, total));
  EXPECT_FLOAT_EQ(total, 4000.f);
  EXPECT_FLOAT_EQ(used, 3000.f);
  EXPECT_FALSE(parse_meminfo("MemTotal: 100 kB\n", used, total));
  EXPECT_TRUE(std::isnan(used));
}

TEST(SystemProbe, ReadsConfiguredFilesAndNamesWhatIsMissing)
{
  TempDir d;
  SystemPaths p = system_paths();  // the robot's scale (millidegrees); the files are this test's
  p.cpu_temperature = d.write("thermal/temp", "61500\n");
  p.loadavg = d.write("loadavg", "0.50 0.40 0.30 1/100 42\n");
  p.meminfo = d.write("meminfo", "MemTotal: 2048 kB\nMemAvailable: 1024 kB\n");
  auto s = read_system(p);
  EXPECT_TRUE(s.error.empty()) << s.error;
  EXPECT_FLOAT_EQ(s.cpu_temperature_c, 61.5f);
  EXPECT_FLOAT_EQ(s.load_1min, 0.5f);
  EXPECT_FLOAT_EQ(s.memory_total_mb, 2.f);
  EXPECT_FLOAT_EQ(s.memory_used_mb, 1.f);

  p.cpu_temperature = (d.path() / "no_such_zone" / "temp").string();
  p.meminfo = d.write("meminfo", "garbage\n");
  s = read_system(p);
  EXPECT_TRUE(std::isnan(s.cpu_temperature_c));
  EXPECT_TRUE(std::isnan(s.memory_used_mb));
  EXPECT_FLOAT_EQ(s.load_1min, 0.5f);
  EXPECT_NE(s.error.find("no_such_zone"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("meminfo"), std::string::npos) << s.error;
}

TEST(ConfigHash, ChangesWithAnyFileAndIsStable)
{
  TempDir d;
  d.write("health.yaml", "a: 1\n");
  d.write("qos/naostack.xml", "<dds/>\n");
  const auto h1 = hash_config_dir(d.path().string());
  EXPECT_EQ(h1.size(), 16u);
  EXPECT_EQ(h1, hash_config_dir(d.path().string()));
  d.write("qos/naostack.xml", "<dds />\n");
  const auto h2 = hash_config_dir(d.path().string());
  EXPECT_NE(h1, h2);
  d.write("extra.yaml", "");
  EXPECT_NE(h2, hash_config_dir(d.path().string()));
}
