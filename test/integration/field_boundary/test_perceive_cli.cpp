// naostack-perceive as a process: a PNG and the same picture as raw YUYV give the boundary
// where the picture's green ends; --naive adds the baseline; without a pose it warns and scans
// the whole image (the fallback), --pose FILE sets the pose; bad input fails naming the file.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "test/support/process.hpp"
#include "tools/perceive/image_io.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {

// Grey above row `edge`, carpet green (the sim's rgb 40,135,45) below, a white line lower down.
cv::Mat picture(int edge)
{
  cv::Mat bgr(480, 640, CV_8UC3, cv::Scalar(95, 100, 105));
  cv::rectangle(bgr, {0, edge}, {639, 479}, cv::Scalar(45, 135, 40), cv::FILLED);
  cv::line(bgr, {0, 400}, {639, 380}, cv::Scalar(225, 225, 225), 3);
  return bgr;
}

std::vector<double> rows_every_32(const std::string& json, const std::string& member)
{
  const std::regex re("\"" + member + "\":\\{[^}]*\"row_every_32_px\":\\[([^\\]]*)\\]");
  std::smatch m;
  std::vector<double> out;
  if (!std::regex_search(json, m, re)) return out;
  std::stringstream ss(m[1].str());
  std::string v;
  while (std::getline(ss, v, ',')) out.push_back(std::stod(v));
  return out;
}

int run(const std::vector<std::string>& args, std::string* out, std::string* err = nullptr)
{
  std::vector<std::string> argv{test::bin("naostack-perceive")};
  argv.insert(argv.end(), args.begin(), args.end());
  test::Process p(argv);
  const int rc = p.wait(30s);
  if (out) *out = p.out();
  if (err) *err = p.err();
  return rc;
}

}  // namespace

TEST(ImageIo, BgrToYuyvKeepsCarpetColours)
{
  const auto y = perceive::bgr_to_yuyv(picture(300));
  ASSERT_EQ(y.width, 640);
  ASSERT_EQ(y.height, 480);
  // Row 350, column 10: carpet green, BT.601 full range: Y 96, Cb 99, Cr 88 (+-2).
  const uint8_t* m = &y.data[(350 * 640 + 10) * 2];
  EXPECT_NEAR(m[0], 96, 2);
  EXPECT_NEAR(m[1], 99, 2);
  EXPECT_NEAR(m[3], 88, 2);
  const uint8_t* g = &y.data[(100 * 640 + 10) * 2];
  EXPECT_NEAR(g[1], 126, 3);  // grey floor: neutral chroma
  EXPECT_NEAR(g[3], 131, 3);
}

TEST(PerceiveCli, BoundaryFromPngAndRawAgree)
{
  test::TempDir dir;
  const int edge = 300;
  ASSERT_TRUE(cv::imwrite((dir / "f.png").string(), picture(edge)));
  const auto yuyv = perceive::bgr_to_yuyv(picture(edge));
  {
    std::ofstream f(dir / "f.yuyv", std::ios::binary);
    f.write(reinterpret_cast<const char*>(yuyv.data.data()), static_cast<std::streamsize>(yuyv.data.size()));
  }
  std::string png_out, raw_out;
  ASSERT_EQ(run({"--naive", "--overlay", (dir / "o.png").string(), (dir / "f.png").string()}, &png_out), 0);
  ASSERT_EQ(run({"--raw", "640x480", (dir / "f.yuyv").string()}, &raw_out), 0);
  EXPECT_NE(png_out.find("\"valid\":true"), std::string::npos) << png_out;
  const auto rows = rows_every_32(png_out, "field_boundary");
  ASSERT_EQ(rows.size(), 20u) << png_out;
  for (double r : rows) EXPECT_NEAR(r, edge, 1.0);
  EXPECT_EQ(rows, rows_every_32(raw_out, "field_boundary"));
  const auto naive = rows_every_32(png_out, "field_boundary_naive");
  ASSERT_EQ(naive.size(), 20u);
  for (double r : naive) EXPECT_NEAR(r, edge, 1.0);
  EXPECT_TRUE(std::filesystem::exists(dir / "o.png"));
}

TEST(PerceiveCli, CameraPoseOptionsMoveTheHorizon)
{
  test::TempDir dir;
  ASSERT_TRUE(cv::imwrite((dir / "f.png").string(), picture(300)));
  std::string straight, up;
  ASSERT_EQ(run({(dir / "f.png").string()}, &straight), 0);
  ASSERT_EQ(run({"--head-pitch", "-0.2", (dir / "f.png").string()}, &up), 0);
  const std::regex re("\"horizon_row\":([-0-9.e]+)");
  std::smatch a, b;
  ASSERT_TRUE(std::regex_search(straight, a, re));
  ASSERT_TRUE(std::regex_search(up, b, re));
  // Head up (negative pitch) moves the horizon down the image.
  EXPECT_GT(std::stod(b[1]), std::stod(a[1]) + 50);
}

TEST(PerceiveCli, WithoutAPoseItWarnsAndScansTheWholeImage)
{
  test::TempDir dir;
  // The edge high up in the image, above the standing robot's horizon (row 227).
  ASSERT_TRUE(cv::imwrite((dir / "f.png").string(), picture(60)));
  std::string out, err;
  ASSERT_EQ(run({(dir / "f.png").string()}, &out, &err), 0);
  EXPECT_NE(err.find("warning: no camera pose"), std::string::npos) << err;
  EXPECT_NE(out.find("\"pose\":\"fallback\""), std::string::npos) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("\"horizon_row\":([-0-9.e]+)")));
  EXPECT_LT(std::stod(m[1]), 0);  // above the image
  const auto rows = rows_every_32(out, "field_boundary");
  ASSERT_EQ(rows.size(), 20u) << out;
  for (double r : rows) EXPECT_NEAR(r, 60, 1.0);  // not clipped to a horizon
}

TEST(PerceiveCli, PoseFileSetsTheCameraPose)
{
  test::TempDir dir;
  ASSERT_TRUE(cv::imwrite((dir / "f.png").string(), picture(300)));
  dir.write("pose.yaml", "head_yaw: 0\nhead_pitch: -0.2\ntorso_angle_x: 0\ntorso_angle_y: 0\n");
  std::string file_out, opt_out, err;
  ASSERT_EQ(run({"--pose", (dir / "pose.yaml").string(), (dir / "f.png").string()}, &file_out, &err), 0) << err;
  EXPECT_EQ(err.find("warning"), std::string::npos) << err;
  EXPECT_NE(file_out.find("\"pose\":\"file\""), std::string::npos) << file_out;
  ASSERT_EQ(run({"--head-pitch", "-0.2", (dir / "f.png").string()}, &opt_out, &err), 0);
  EXPECT_NE(opt_out.find("\"pose\":\"options\""), std::string::npos) << opt_out;
  const std::regex re("\"horizon_row\":([-0-9.e]+)");
  std::smatch a, b;
  ASSERT_TRUE(std::regex_search(file_out, a, re));
  ASSERT_TRUE(std::regex_search(opt_out, b, re));
  EXPECT_EQ(a[1], b[1]);
  dir.write("bad.yaml", "head_yaw: 0\nhead_pitch: x\ntorso_angle_x: 0\ntorso_angle_y: 0\n");
  EXPECT_EQ(run({"--pose", (dir / "bad.yaml").string(), (dir / "f.png").string()}, &file_out, &err), 1);
  EXPECT_NE(err.find("bad.yaml"), std::string::npos) << err;
  EXPECT_NE(err.find("head_pitch"), std::string::npos) << err;
}

TEST(PerceiveCli, BadInputFailsNamingIt)
{
  test::TempDir dir;
  std::string out, err;
  EXPECT_EQ(run({(dir / "missing.png").string()}, &out, &err), 1);
  EXPECT_NE(err.find("missing.png"), std::string::npos) << err;
  dir.write("short.yuyv", "abc");
  EXPECT_EQ(run({"--raw", "640x480", (dir / "short.yuyv").string()}, &out, &err), 1);
  EXPECT_NE(err.find("needs 614400 bytes"), std::string::npos) << err;
  EXPECT_EQ(run({"--camera", "middle", "x.png"}, &out, &err), 2);
  EXPECT_NE(err.find("middle"), std::string::npos) << err;
}

TEST(PerceiveCli, RobotOptionAppliesThatRobotsCameraCalibration)
{
  // A robot whose upper camera looks 2 deg further down than the model: with --robot its
  // calibration moves the horizon up by f * tan(2 deg), about 21 px at 640x480; no file: an error.
  test::TempDir dir("naostack-perceive-robot");
  const std::string png = (dir / "p.png").string();
  ASSERT_TRUE(cv::imwrite(png, picture(200)));
  const std::filesystem::path src = std::getenv("NAOSTACK_CONFIG_DIR") ? std::getenv("NAOSTACK_CONFIG_DIR") : "config";
  const auto cfg = dir / "config";
  std::filesystem::create_directories(cfg);
  for (const char* f : {"camera.yaml", "field_boundary.yaml", "field_color.yaml", "visual_obstacles.yaml"})
    std::filesystem::copy_file(src / f, cfg / f);
  dir.write("config/robots/nao7/camera.yaml", "calibration:\n  upper:\n    pitch_deg: 2.0\n");
  const std::string pose = dir.write("pose.yaml", "head_yaw: 0\nhead_pitch: 0.1\ntorso_angle_x: 0\ntorso_angle_y: 0\n");
  auto horizon = [](const std::string& json) {
    std::smatch m;
    if (!std::regex_search(json, m, std::regex("\"horizon_row\":(-?[0-9.e+-]+)"))) return 1e9;
    return std::stod(m[1]);
  };
  std::string plain, calibrated, err;
  ASSERT_EQ(run({"--config-dir", cfg.string(), "--pose", pose, png}, &plain), 0);
  ASSERT_EQ(run({"--config-dir", cfg.string(), "--pose", pose, "--robot", "nao7", png}, &calibrated, &err), 0) << err;
  const double f = 320.0 / std::tan(56.3 / 2 * M_PI / 180);
  EXPECT_NEAR(horizon(plain) - horizon(calibrated), f * std::tan(2.0 * M_PI / 180), 1.5) << plain << "\n" << calibrated;
  EXPECT_NE(calibrated.find("\"robot_calibration\":\"nao7\""), std::string::npos);
  EXPECT_EQ(run({"--config-dir", cfg.string(), "--pose", pose, "--robot", "nao8", png}, nullptr, &err), 1);
  EXPECT_NE(err.find("nao8/camera.yaml: no calibration for robot nao8"), std::string::npos) << err;
}
