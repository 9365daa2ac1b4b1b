// naostack-eval-real as a process on the real images: one JSON object with every set, every
// image, the figures' members and a sane ground truth; bad input fails naming it. The figures
// themselves are not asserted (the detectors are being changed; docs/benchmarks.md has them).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include <yaml-cpp/yaml.h>

#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

const fs::path kData = NAOSTACK_REALIMAGES;

int run(const std::vector<std::string>& args, std::string* out, std::string* err)
{
  std::vector<std::string> argv{test::bin("naostack-eval-real")};
  argv.insert(argv.end(), args.begin(), args.end());
  test::Process p(argv);
  const int rc = p.wait(240s);
  *out = p.out();
  *err = p.err();
  return rc;
}

}  // namespace

TEST(EvalRealCli, EveryImageOfEverySetIsReportedWithSaneTruth)
{
  if (!fs::is_directory(kData)) GTEST_SKIP() << "real images not found at " << kData << " (../shared/realimages)";
  test::TempDir dir;
  std::string out, err;
  ASSERT_EQ(run({"--data", kData.string(), "--overlay", (dir / "ov").string()}, &out, &err), 0) << err;
  const YAML::Node j = YAML::Load(out);
  ASSERT_TRUE(j.IsMap()) << out;
  for (const char* set : {"hulks_labelled", "hulks_unlabelled", "uva"}) {
    const YAML::Node s = j["sets"][set];
    ASSERT_TRUE(s.IsMap()) << set;
    for (const char* k : {"boundary", "naive", "obstacles"}) EXPECT_TRUE(s[k].IsMap()) << set << "." << k;
    for (const char* k : {"median_px", "within4_share", "columns", "images"})
      EXPECT_TRUE(s["boundary"][k]) << set << "." << k;
  }
  for (const char* k : {"boundary", "naive", "obstacles"}) EXPECT_TRUE(j["overall"][k].IsMap()) << k;
  EXPECT_EQ(j["sets"]["hulks_unlabelled"]["obstacles"]["scored"].as<bool>(), true);
  EXPECT_GT(j["sets"]["hulks_unlabelled"]["obstacles"]["robots_visible_feet"].as<int>(), 20);
  // The uva set names its fit per place, with a residual for each frame convention.
  const YAML::Node places = j["sets"]["uva"]["places"];
  ASSERT_TRUE(places.IsMap());
  EXPECT_EQ(places.size(), 9u);
  for (const auto& kv : places) {
    EXPECT_TRUE(kv.second["conventions"]["as_given"]["residual_px"]) << kv.first;
    EXPECT_TRUE(kv.second["conventions"]["mirrored_y"]["residual_px"]) << kv.first;
    EXPECT_NEAR(kv.second["camera_height_top_m"].as<double>(), 0.5, 0.1) << kv.first;
  }

  // Every image once: 4 labelled, 10 unlabelled, 9 places x 2 cameras.
  std::map<std::string, std::set<std::string>> seen;
  const YAML::Node images = j["images"];
  ASSERT_TRUE(images.IsSequence());
  for (const auto& im : images) {
    const auto set = im["set"].as<std::string>();
    const auto name = im["image"].as<std::string>();
    EXPECT_TRUE(seen[set].insert(name).second) << "twice: " << set << " " << name;
    const YAML::Node b = im["boundary"];
    ASSERT_TRUE(b["reported"] && b["expected"] && b["median_px"] && b["within4_share"]) << name;
    EXPECT_TRUE(im["naive"]["median_px"]) << name;
    EXPECT_TRUE(im["obstacles"]["detections"]) << name;
    if (b["columns"].as<int>() > 0) {
      // Errors are distances in one image column: never more than the image height.
      EXPECT_GE(b["median_px"].as<double>(), 0) << name;
      EXPECT_LE(b["median_px"].as<double>(), 480) << name;
      EXPECT_LE(b["columns"].as<int>(), 80) << name;
    }
    if (set == "hulks_labelled") {
      // Mask truth: every column known, the rows inside the image, and all four show field.
      EXPECT_EQ(im["truth"]["columns_known"].as<int>(), 640) << name;
      EXPECT_EQ(im["truth"]["rows_outside_image"].as<int>(), 0) << name;
      EXPECT_TRUE(b["expected"].as<bool>()) << name;
    }
    if (set != "uva") {
      EXPECT_EQ(im["truth"]["pose"].as<std::string>(), "fallback") << name;
    }
    const std::string png = name.ends_with(".jpg") ? name.substr(0, name.size() - 4) + ".png" : name;
    EXPECT_TRUE(fs::exists(dir / "ov" / set / png)) << "overlay of " << set << "/" << name;
  }
  EXPECT_EQ(seen["hulks_labelled"].size(), 4u);
  EXPECT_EQ(seen["hulks_unlabelled"].size(), 10u);
  EXPECT_EQ(seen["uva"].size(), 18u);
  for (const auto& e : fs::directory_iterator(kData / "hulks" / "unlabelled"))
    EXPECT_TRUE(seen["hulks_unlabelled"].count(e.path().filename().string())) << "not labelled: " << e.path();
}

TEST(EvalRealCli, BadInputFailsNamingIt)
{
  test::TempDir dir;
  std::string out, err;
  EXPECT_EQ(run({"--data", (dir / "nowhere").string()}, &out, &err), 1);
  EXPECT_NE(err.find("nowhere"), std::string::npos) << err;
  if (!fs::is_directory(kData)) GTEST_SKIP() << "real images not found at " << kData;
  dir.write("l.yaml", "set: s\nwidth: 640\nheight: 480\nprecision_px: 3\nimages:\n  nosuch.png:\n    boundary: none\n");
  EXPECT_EQ(run({"--data", kData.string(), "--set", "hulks_unlabelled", "--labels", (dir / "l.yaml").string()}, &out,
                &err),
            1);
  EXPECT_NE(err.find("nosuch.png"), std::string::npos) << err;
  dir.write("w.yaml",
            "set: s\nwidth: 320\nheight: 240\nprecision_px: 3\nimages:\n  00189_RGB.png:\n    boundary: none\n");
  EXPECT_EQ(run({"--data", kData.string(), "--set", "hulks_unlabelled", "--labels", (dir / "w.yaml").string()}, &out,
                &err),
            1);
  EXPECT_NE(err.find("expected 320x240"), std::string::npos) << err;
  EXPECT_EQ(run({"--set", "moon"}, &out, &err), 2);
}
