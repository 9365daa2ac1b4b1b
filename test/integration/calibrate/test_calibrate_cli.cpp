// naostack-calibrate as a team runs it: a (rendered) image of the field from a robot whose upper
// camera is mounted 1.5 deg lower and 0.8 deg rolled, the pose file of that moment; the command
// prints the corrections and the residuals as JSON and writes the robot's camera.yaml overlay,
// which the camera node's calibration table then reads. Bad input fails with the reason.
#include <cmath>
#include <regex>

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "services/common/geometry/calibration_table.hpp"
#include "sim/render/render.hpp"
#include "test/support/process.hpp"
#include "tools/perceive/image_io.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {
constexpr double kDeg = M_PI / 180.0;

std::filesystem::path config_dir()
{
  const char* c = std::getenv("NAOSTACK_CONFIG_DIR");
  return c ? c : "config";
}

double json_number(const std::string& json, const std::string& key_path)
{
  const std::regex re(key_path + "\":(-?[0-9.eE+-]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) throw std::runtime_error("no " + key_path + " in " + json);
  return std::stod(m[1]);
}

struct CliRun {
  int rc;
  std::string out, err;
};
CliRun calibrate(const std::vector<std::string>& args)
{
  std::vector<std::string> argv{test::bin("naostack-calibrate")};
  argv.insert(argv.end(), args.begin(), args.end());
  test::Process p(argv);
  const int rc = p.wait(60s);
  return {rc, p.out(), p.err()};
}

// Renders the upper camera of a robot at (-2, 0.8, 0.2) with head pitch 0.25 and the given true
// mounting; writes IMAGE.png and the pose file; returns their paths.
std::pair<std::string, std::string> shot(const test::TempDir& dir, const geometry::ExtrinsicCalibration& truth,
                                         bool with_place = true)
{
  sim::Scenario s = sim::load_scenario(config_dir() / "scenarios" / "empty_field.yaml");
  s.robot_path.keys = {{0.0, {-2.0, 0.8, 0.2}}};
  s.head = {};
  s.head.pitch_rad = 0.25;
  s.lighting.variation = 0;
  const sim::World w(s);
  sim::Renderer r(w);
  sim::WorldState st;
  w.at(0, st);
  const auto cm = geometry::camera_matrix(geometry::CameraId::Upper, st.joints, st.torso_angle_x, st.torso_angle_y,
                                          truth, geometry::Intrinsics::nao_v6());
  perceive::YuyvImage img{640, 480, std::vector<uint8_t>(r.frame_bytes())};
  r.render(st, cm, 3, img.data.data());
  const std::string png = (dir / "upper.png").string();
  EXPECT_TRUE(cv::imwrite(png, perceive::yuyv_to_bgr(img)));
  std::string pose = "head_yaw: " + std::to_string(st.joints[geometry::HeadYaw]) +
                     "\nhead_pitch: " + std::to_string(st.joints[geometry::HeadPitch]) +
                     "\ntorso_angle_x: " + std::to_string(st.torso_angle_x) +
                     "\ntorso_angle_y: " + std::to_string(st.torso_angle_y) + "\n";
  if (with_place)
    pose += "x: " + std::to_string(st.robot.x) + "\ny: " + std::to_string(st.robot.y) +
            "\nheading: " + std::to_string(st.robot.theta) + "\n";
  return {png, dir.write(with_place ? "pose.yaml" : "pose-no-place.yaml", pose)};
}
}  // namespace

TEST(CalibrateCli, FitsTheOffsetPrintsJsonAndWritesTheOverlay)
{
  test::TempDir dir("naostack-calibcli");
  geometry::ExtrinsicCalibration truth;
  truth.upper = {0.8 * kDeg, 1.5 * kDeg, 0.0};
  const auto [png, pose] = shot(dir, truth);
  // A team's config folder (the detectors' files and camera.yaml); the robot's overlay already
  // has another key, which is kept.
  const auto cfg = dir / "config";
  std::filesystem::create_directories(cfg);
  for (const char* f : {"camera.yaml", "field_color.yaml", "field_boundary.yaml"})
    std::filesystem::copy_file(config_dir() / f, cfg / f);
  const std::string overlay = dir.write("config/robots/nao9/camera.yaml", "retry_s: 2.0\n");
  const CliRun r = calibrate({"--shot", "upper," + png + "," + pose, "--write", overlay, "--config-dir", cfg.string()});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NEAR(json_number(r.out, "\"calibration\":\\{\"upper\":\\{\"roll_deg"), 0.8, 0.2) << r.out;
  EXPECT_NEAR(json_number(r.out, "\"calibration\":\\{\"upper\":\\{\"roll_deg\":[-0-9.e]+,\"pitch_deg"), 1.5, 0.2)
      << r.out;
  const double before = json_number(r.out, "\"residual_before_px"), after = json_number(r.out, "\"residual_after_px");
  EXPECT_LT(after, before / 2) << r.out;
  EXPECT_GT(json_number(r.out, "\"matched"), 200) << r.out;

  // The overlay as the camera node reads it (config/camera.yaml plus this robot's file).
  const auto got = geometry::read_calibration(cfg, cfg / "robots/nao9");
  EXPECT_NEAR(got.upper.pitch_rad / kDeg, 1.5, 0.2);
  EXPECT_NEAR(got.upper.roll_rad / kDeg, 0.8, 0.2);
  EXPECT_EQ(got.lower.pitch_rad, 0.0);
  const auto params = runtime::Params::load(cfg / "camera.yaml", {overlay});
  EXPECT_EQ(params.get<double>("retry_s"), 2.0);

  // Starting from the robot's written calibration (--robot), the image is explained before the fit.
  const CliRun again =
      calibrate({"--shot", "upper," + png + "," + pose, "--robot", "nao9", "--config-dir", cfg.string()});
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_NEAR(json_number(again.out, "\"start\":\\{\"upper\":\\{\"roll_deg\":[-0-9.e]+,\"pitch_deg"),
              got.upper.pitch_rad / kDeg, 0.01)
      << again.out;
  EXPECT_NEAR(json_number(again.out, "\"residual_before_px"), after, 0.05) << again.out;
}

TEST(CalibrateCli, BadInputFailsWithTheReason)
{
  test::TempDir dir("naostack-calibcli-bad");
  const auto [png, pose] = shot(dir, {});
  const auto [png2, no_place] = shot(dir, {}, false);
  (void)png2;
  CliRun r = calibrate({"--shot", "upper," + png + "," + no_place});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find(no_place + ": no robot place (x, y, heading)"), std::string::npos) << r.err;

  cv::Mat small = cv::imread(png);
  cv::Mat half;
  cv::resize(small, half, {320, 240});
  const std::string small_png = (dir / "small.png").string();
  cv::imwrite(small_png, half);
  r = calibrate({"--shot", "upper," + small_png + "," + pose});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("small.png: image is 320x240"), std::string::npos) << r.err;

  r = calibrate({"--shot", "middle," + png + "," + pose});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("camera must be upper or lower"), std::string::npos) << r.err;

  r = calibrate({});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("no --shot given"), std::string::npos) << r.err;

  r = calibrate({"--shot", "upper," + png + "," + pose, "--write", (dir / "calib.yaml").string()});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("a file named camera.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "calib.yaml"));
}
