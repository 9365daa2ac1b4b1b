// ParamTable: one declaration gives the reader, the limit checks with `file: key 'x': ...` errors,
// the check of a struct built in code, and the description. Diagnostics: prefix, severity, rate
// limit per key.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include "services/runtime/description.hpp"
#include "services/runtime/diagnostics.hpp"
#include "services/runtime/param_table.hpp"

namespace rt = naostack::runtime;

namespace {

enum class Driver { fake, v4l2 };
struct Cone {
  double x_m;
  double angle_rad;
};
struct Config {
  int cells;
  double size_m;
  bool enabled;
  std::string name;
  Driver driver;
  std::vector<double> gains;
  uint8_t small;
  std::array<Cone, 2> cones;
};

const rt::ParamTable<Cone>& cone_table()
{
  static const auto t = rt::ParamTable<Cone>()
                            .number("x_m", &Cone::x_m, rt::in(-1, 1), "m", "origin")
                            .number("angle_deg", &Cone::angle_rad, rt::in(-180, 180), "deg", "axis", M_PI / 180);
  return t;
}

const rt::ParamTable<Config>& table()
{
  static const auto t =
      rt::ParamTable<Config>()
          .number("grid.cells", &Config::cells, rt::in(4, 1024), "cells", "cells per side")
          .number("grid.size_m", &Config::size_m, rt::above(0), "m", "side length")
          .flag("enabled", &Config::enabled, "on or off")
          .text("name", &Config::name, {}, "a name", true)
          .choice("driver", &Config::driver, {{"fake", Driver::fake}, {"v4l2", Driver::v4l2}}, "capture driver")
          .numbers("gains", &Config::gains, rt::at_least(0), 1, 3, "", "gains")
          .number("small", &Config::small, rt::any_number(), "", "a byte")
          .nested(
              "cones.left.", [](Config& c) -> Cone& { return c.cones[0]; }, cone_table())
          .nested(
              "cones.right.", [](Config& c) -> Cone& { return c.cones[1]; }, cone_table())
          .rule("grid.size_m",
                [](const Config& c) { return c.size_m / c.cells < 0.01 ? "cells smaller than 1 cm" : ""; });
  return t;
}

const char* kGood = R"(
grid:
  cells: 80
  size_m: 2.7
enabled: true
name: robot
driver: v4l2
gains: [1, 2.5]
small: 7
cones:
  left: {x_m: 0.05, angle_deg: 22.5}
  right: {x_m: 0.05, angle_deg: -22.5}
)";

std::string with(const std::string& from, const std::string& to)
{
  std::string s = kGood;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

// The message of the ParamError `yaml` gives, "" if it reads.
std::string error_of(const std::string& yaml)
{
  try {
    table().read(rt::Params::from_string(yaml, "test.yaml"));
  } catch (const rt::ParamError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ParamTable, ReadsEveryDeclaredKeyIntoTheStruct)
{
  const auto p = rt::Params::from_string(kGood, "test.yaml");
  const Config c = table().read(p);
  EXPECT_EQ(c.cells, 80);
  EXPECT_DOUBLE_EQ(c.size_m, 2.7);
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.name, "robot");
  EXPECT_EQ(c.driver, Driver::v4l2);
  EXPECT_EQ(c.gains, (std::vector<double>{1, 2.5}));
  EXPECT_EQ(c.small, 7);
  EXPECT_DOUBLE_EQ(c.cones[0].x_m, 0.05);
  EXPECT_NEAR(c.cones[0].angle_rad, 22.5 * M_PI / 180, 1e-12);  // scaled from the file's degrees
  EXPECT_NEAR(c.cones[1].angle_rad, -22.5 * M_PI / 180, 1e-12);
  EXPECT_NO_THROW(p.check_all_used());  // every key of the file was read
}

TEST(ParamTable, ValueOutsideItsLimitsNamesFileKeyLimitsAndValue)
{
  EXPECT_EQ(error_of(with("cells: 80", "cells: 2")), "test.yaml: key 'grid.cells': expected 4..1024, got 2");
  EXPECT_EQ(error_of(with("size_m: 2.7", "size_m: 0")), "test.yaml: key 'grid.size_m': expected > 0, got 0");
  EXPECT_EQ(error_of(with("angle_deg: -22.5", "angle_deg: -200")),
            "test.yaml: key 'cones.right.angle_deg': expected -180..180, got -200");
  EXPECT_EQ(error_of(with("small: 7", "small: 300")), "test.yaml: key 'small': integer out of range, got 300");
  EXPECT_EQ(error_of(with("gains: [1, 2.5]", "gains: [1, -2]")),
            "test.yaml: key 'gains': element 1: expected >= 0, got -2");
  EXPECT_EQ(error_of(with("gains: [1, 2.5]", "gains: [1, 2, 3, 4]")),
            "test.yaml: key 'gains': expected 1..3 elements, got 4");
}

TEST(ParamTable, WrongTypeMissingKeyAndUnknownChoiceAreNamed)
{
  EXPECT_EQ(error_of(with("cells: 80", "cells: many")), "test.yaml: key 'grid.cells': expected an integer, got 'many'");
  EXPECT_EQ(error_of(with("enabled: true", "enabled: maybe")),
            "test.yaml: key 'enabled': expected true or false, got 'maybe'");
  EXPECT_EQ(error_of(with("driver: v4l2", "driver: usb")),
            "test.yaml: key 'driver': expected one of: fake, v4l2, got 'usb'");
  EXPECT_EQ(error_of(with("name: robot", "name: \"\"")), "test.yaml: key 'name': must not be empty");
  EXPECT_EQ(error_of(with("size_m: 2.7", "size_m: .nan")),
            "test.yaml: key 'grid.size_m': expected a number, got '.nan'");
  EXPECT_NE(error_of(with("  size_m: 2.7\n", "")).find("key 'grid.size_m': missing"), std::string::npos);
}

TEST(ParamTable, RuleAcrossKeysNamesTheKeyToChange)
{
  EXPECT_EQ(error_of(with("cells: 80", "cells: 1000")), "test.yaml: key 'grid.size_m': cells smaller than 1 cm");
}

TEST(ParamTable, OverlayValueErrorNamesTheOverlayFile)
{
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("param_table_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "base.yaml") << kGood;
  std::ofstream(dir / "overlay.yaml") << "grid:\n  cells: 3\n";
  try {
    table().read(rt::Params::load(dir / "base.yaml", {dir / "overlay.yaml"}));
    ADD_FAILURE() << "no error";
  } catch (const rt::ParamError& e) {
    EXPECT_EQ(e.file(), (dir / "overlay.yaml").string());
    EXPECT_EQ(e.key(), "grid.cells");
  }
  fs::remove_all(dir);
}

TEST(ParamTable, CheckAppliesTheSameLimitsToAStructBuiltInCode)
{
  Config c = table().read(rt::Params::from_string(kGood, "test.yaml"));
  EXPECT_EQ(table().check(c), "");
  c.cones[1].angle_rad = 3.5;  // about 200.5 deg: beyond 180 in the file's unit
  EXPECT_EQ(table().check(c).rfind("cones.right.angle_deg: expected -180..180, got 200.5", 0), 0u) << table().check(c);
  c.cones[1].angle_rad = 0;
  c.cells = 2000;
  EXPECT_EQ(table().check(c), "grid.cells: expected 4..1024, got 2000");
  c.cells = 1000;
  EXPECT_EQ(table().check(c), "grid.size_m: cells smaller than 1 cm");
  c.cells = 80;
  c.size_m = std::nan("");
  EXPECT_EQ(table().check(c), "grid.size_m: expected > 0, got nan");
}

TEST(ParamTable, DescribeListsEveryKeyWithTypeLimitsUnitMeaningAndValue)
{
  const Config c = table().read(rt::Params::from_string(kGood, "test.yaml"));
  const auto d = table().describe(&c);
  ASSERT_EQ(d.size(), 11u);
  EXPECT_EQ(d[0].key, "grid.cells");
  EXPECT_EQ(d[0].type, "int");
  EXPECT_EQ(d[0].limits, "4..1024");
  EXPECT_EQ(d[0].unit, "cells");
  EXPECT_EQ(d[0].doc, "cells per side");
  EXPECT_EQ(d[0].value, "80");
  EXPECT_EQ(d[4].limits, "one of: fake, v4l2");
  EXPECT_EQ(d[4].value, "v4l2");
  EXPECT_EQ(d[5].limits, "1..3 elements, each >= 0");
  EXPECT_EQ(d[5].value, "[1, 2.5]");
  EXPECT_EQ(d[8].key, "cones.left.angle_deg");
  EXPECT_EQ(d[8].value, "22.5");  // in the file's unit
  EXPECT_EQ(d[10].key, "cones.right.angle_deg");
  EXPECT_EQ(table().describe()[0].value, "");  // without values
}

TEST(NodeDescription, JsonAndMarkdownCarryEveryPart)
{
  rt::NodeDescription d;
  d.node = "n";
  d.inputs.push_back({"nao/sensors", "nao::SensorFrame", "sensors", ""});
  d.outputs.push_back({"nao/us_obstacles", "nao::UsObstacles", "realtime", ""});
  d.timers.push_back({2.0, "forget"});
  d.params = table().describe();
  const std::string j = rt::to_json(d);
  EXPECT_NE(j.find(R"({"topic": "nao/sensors", "type": "nao::SensorFrame", "profile": "sensors", "partition": ""})"),
            std::string::npos)
      << j;
  EXPECT_NE(j.find(R"("timers": [{"period_s": 2, "what": "forget"}])"), std::string::npos) << j;
  EXPECT_NE(j.find(R"({"key": "grid.size_m", "type": "double", "limits": "> 0", "unit": "m", "doc": "side length")"),
            std::string::npos)
      << j;
  const std::string m = rt::to_markdown(d);
  EXPECT_NE(m.find("| `nao/sensors` | `nao::SensorFrame` | sensors |"), std::string::npos) << m;
  EXPECT_NE(m.find("| `grid.cells` | int | 4..1024 | cells | cells per side |"), std::string::npos) << m;
  EXPECT_NE(m.find("Timers: 2 s (forget)"), std::string::npos) << m;
}

TEST(Diagnostics, PrefixSeverityAndOneLinePerKeyPerInterval)
{
  std::ostringstream out;
  rt::Diagnostics d("us_obstacles", std::chrono::hours(1), &out);
  d.report(rt::Severity::warning, "sonar", "bad echo 1");
  d.report(rt::Severity::warning, "sonar", "bad echo 2");
  d.report(rt::Severity::warning, "sonar", "bad echo 3");
  d.report(rt::Severity::error, "socket", "gone");
  int built = 0;
  d.report(rt::Severity::warning, "sonar", [&] {
    ++built;
    return std::string("never built");
  });
  EXPECT_EQ(built, 0);  // held back: the message is not even made
  EXPECT_EQ(out.str(), "[us_obstacles] warning: bad echo 1\n[us_obstacles] error: gone\n");
  EXPECT_EQ(d.printed(), 2u);
  EXPECT_EQ(d.held_back(), 3u);
}

TEST(Diagnostics, NextLineOfAKeySaysHowManyWereHeldBack)
{
  std::ostringstream out;
  rt::Diagnostics d("hal_nao", std::chrono::milliseconds(0), &out);
  d.report(rt::Severity::info, "k", "one");
  EXPECT_EQ(out.str(), "[hal_nao] info: one\n");
  auto now = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  rt::Diagnostics slow("hal_nao", std::chrono::seconds(1), &out, [&] { return now; });
  out.str("");
  slow.report(rt::Severity::warning, "k", "a");
  now += std::chrono::milliseconds(500);
  slow.report(rt::Severity::warning, "k", "b");
  slow.report(rt::Severity::warning, "k", "c");
  now += std::chrono::milliseconds(600);  // 1.1 s after "a"
  slow.report(rt::Severity::warning, "k", "d");
  EXPECT_EQ(out.str(), "[hal_nao] warning: a\n[hal_nao] warning: d (+2 more held back)\n");
}
