// naostack-eval-obstacles as a real process on short stretches of the sim scenarios: it prints
// JSON with the acceptance figures, and those figures hold (empty field: no false positives;
// robots within 4 m found; robots spanning both cameras found once, by stitching where needed).
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {

std::string source_dir()
{
  return NAOSTACK_SOURCE_DIR;
}

// The number after "key": in the JSON object of scenario `scenario` ("total" for the total).
double figure(const std::string& json, const std::string& scenario, const std::string& key)
{
  const size_t at = json.find("\"" + scenario + "\":{");
  if (at == std::string::npos) return -1;
  std::smatch m;
  const std::string rest = json.substr(at);
  if (!std::regex_search(rest, m, std::regex("\"" + key + "\":(-?[0-9.e+-]+)"))) return -1;
  return std::stod(m[1]);
}

std::string run(const std::vector<std::string>& args)
{
  std::vector<std::string> argv{test::bin("naostack-eval-obstacles")};
  argv.insert(argv.end(), args.begin(), args.end());
  test::Process p(argv);
  EXPECT_EQ(p.wait(100s), 0) << p.err();
  return p.out();
}

}  // namespace

TEST(EvalObstacles, EmptyFieldHasNoFalsePositivesAndRobotsWithin4mAreFound)
{
  const std::string out =
      run({"--step-s", "0.5", "--max-frames", "40", source_dir() + "/config/scenarios/empty_field.yaml",
           source_dir() + "/config/scenarios/walk_past_obstacles.yaml"});
  EXPECT_EQ(figure(out, "empty_field", "false_positives"), 0) << out;
  EXPECT_GT(figure(out, "empty_field", "pairs"), 39);
  EXPECT_GT(figure(out, "walk_past_obstacles", "visible_within_4m"), 30) << out;
  EXPECT_GE(figure(out, "walk_past_obstacles", "recall_within_4m"), 0.95) << out;
  const double p95 = figure(out, "walk_past_obstacles", "p95");
  EXPECT_GE(p95, 0.0);
  EXPECT_LE(p95, 0.10);
}

TEST(EvalObstacles, RobotsSpanningBothCamerasAreFoundOnceThroughStitching)
{
  const std::string out = run(
      {"--step-s", "0.5", "--max-frames", "12", source_dir() + "/services/visual_obstacles/scenarios/stitching.yaml"});
  const double robots = figure(out, "stitching", "robots");
  ASSERT_GT(robots, 10) << out;
  EXPECT_GE(figure(out, "stitching", "found_once") / robots, 0.85) << out;
  EXPECT_GT(figure(out, "stitching", "by_stitching"), robots * 0.4) << out;
}
