// foxglove.* messages made from naostack samples (monitor/foxglove/messages.hpp) and the binary
// playback control request (ws_server.hpp), without DDS or sockets.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "monitor/foxglove/messages.hpp"
#include "monitor/foxglove/ws_server.hpp"
#include "services/logger/thumbnail.hpp"

using namespace naostack;
using nlohmann::json;

namespace {

std::vector<uint8_t> unbase64(const std::string& s)
{
  static const std::string abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    if (c == '=') break;
    acc = (acc << 6) | static_cast<uint32_t>(abc.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> bits));
    }
  }
  return out;
}

}  // namespace

TEST(FoxgloveMessages, AThumbnailBecomesAnRgbImageWithEachPixelShownTwiceAsWide)
{
  nao::Thumbnail t;
  t.header().stamp_ns(3'000'000'123ull);
  t.camera(1);
  t.width(2);
  t.height(1);
  t.pixels().push_back(logger::pack655(255, 128, 128));  // white
  t.pixels().push_back(logger::pack655(0, 128, 128));    // black
  const json m = json::parse(foxglove::thumbnail_image(t, "nao6"));
  EXPECT_EQ(m["frame_id"], "nao6/camera/lower");
  EXPECT_EQ(m["width"], 4);
  EXPECT_EQ(m["height"], 1);
  EXPECT_EQ(m["step"], 12);
  EXPECT_EQ(m["encoding"], "rgb8");
  EXPECT_EQ(m["timestamp"]["sec"], 3);
  EXPECT_EQ(m["timestamp"]["nsec"], 123);
  const auto px = unbase64(m["data"]);
  ASSERT_EQ(px.size(), 12u);
  for (int i = 0; i < 6; ++i) EXPECT_GT(px[i], 240) << i;  // two white pixels
  for (int i = 6; i < 12; ++i) EXPECT_LT(px[i], 16) << i;  // two black ones
}

TEST(FoxgloveMessages, BoundaryAndObstaclesAreDrawnScaledToTheImageTheyAnnotate)
{
  nao::FieldBoundary b;
  b.valid(true);
  nao::Point2 p;
  p.x(320);
  p.y(240);
  b.hull_image().push_back(p);
  p.x(640);
  p.y(200);
  b.hull_image().push_back(p);
  nao::VisualObstacles o;
  nao::VisualObstacle v;
  v.foot_image().x(160);
  v.foot_image().y(400);
  v.width_m(0.4f);
  v.height_m(0.6f);
  o.obstacles().push_back(v);
  const json m = json::parse(foxglove::image_annotations(&b, &o, 0.125, 0.125, 1));
  ASSERT_EQ(m["points"].size(), 2u);
  EXPECT_EQ(m["points"][0]["type"], 3);  // the hull as a line strip
  EXPECT_DOUBLE_EQ(m["points"][0]["points"][0]["x"].get<double>(), 40);
  EXPECT_DOUBLE_EQ(m["points"][0]["points"][1]["y"].get<double>(), 25);
  ASSERT_EQ(m["circles"].size(), 1u);
  EXPECT_DOUBLE_EQ(m["circles"][0]["position"]["x"].get<double>(), 20);
  EXPECT_DOUBLE_EQ(m["circles"][0]["position"]["y"].get<double>(), 50);
  EXPECT_EQ(m["texts"][0]["text"], "0.40 x 0.60 m");
  // An invalid boundary draws nothing; NaN coordinates from the network stay valid JSON.
  b.valid(false);
  v.foot_image().x(std::nanf(""));
  o.obstacles()[0] = v;
  const json n = json::parse(foxglove::image_annotations(&b, &o, 1, 1, 1));
  EXPECT_TRUE(n["points"].empty());
  EXPECT_DOUBLE_EQ(n["circles"][0]["position"]["x"].get<double>(), 0);
}

TEST(FoxgloveMessages, ObstaclesAreCylindersInTheRobotsFrameAndTruthIsOnTheField)
{
  nao::ObstacleModel m;
  nao::TrackedObstacle t;
  t.position_m().x(1.2f);
  t.position_m().y(-0.5f);
  t.covariance().xx(0.04f);  // sd 0.2 m: 0.4 m wide
  m.obstacles().push_back(t);
  const json s = json::parse(foxglove::obstacle_scene(m, "nao6"));
  const auto& e = s["entities"][0];
  EXPECT_EQ(e["frame_id"], "nao6");
  ASSERT_EQ(e["cylinders"].size(), 1u);
  EXPECT_NEAR(e["cylinders"][0]["pose"]["position"]["x"].get<double>(), 1.2, 1e-6);
  EXPECT_NEAR(e["cylinders"][0]["size"]["x"].get<double>(), 0.4, 1e-6);
  nao::GroundTruth g;
  g.robot_pose_field().x_m(-2);
  g.robot_pose_field().theta_rad(static_cast<float>(M_PI));
  g.ball_field_m().x(1);
  const json gt = json::parse(foxglove::ground_truth_scene(g, "sim"));
  const auto& ge = gt["entities"][0];
  EXPECT_EQ(ge["frame_id"], "field");
  EXPECT_DOUBLE_EQ(ge["cubes"][0]["pose"]["position"]["x"].get<double>(), -2);
  EXPECT_NEAR(ge["cubes"][0]["pose"]["orientation"]["z"].get<double>(), 1, 1e-6);  // facing -x
  EXPECT_DOUBLE_EQ(ge["spheres"][0]["pose"]["position"]["x"].get<double>(), 1);
}

TEST(FoxgloveMessages, SchemasAreKnownByNameOnly)
{
  for (const char* name : {foxglove::kRawImage, foxglove::kImageAnnotations, foxglove::kSceneUpdate}) {
    const json s = json::parse(foxglove::json_schema(name));
    EXPECT_EQ(s["title"], name);
  }
  EXPECT_EQ(json::parse(foxglove::json_schema(foxglove::kRawImage))["properties"]["data"]["contentEncoding"], "base64");
  EXPECT_THROW(foxglove::json_schema("foxglove.Nothing"), std::invalid_argument);
}

TEST(FoxglovePlayback, ARequestParsesAndTruncatedOnesAreRefused)
{
  std::vector<uint8_t> d(18 + 4);
  d[0] = 1;  // pause
  const float speed = 2.5f;
  std::memcpy(&d[1], &speed, 4);
  d[5] = 1;
  const uint64_t seek = 1'767'225'600'500'000'000ull;
  std::memcpy(&d[6], &seek, 8);
  const uint32_t len = 4;
  std::memcpy(&d[14], &len, 4);
  std::memcpy(&d[18], "r-17", 4);
  const auto r = foxglove::parse_playback_request(d.data(), d.size());
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->play);
  EXPECT_FLOAT_EQ(r->speed, 2.5f);
  ASSERT_TRUE(r->seek_ns);
  EXPECT_EQ(*r->seek_ns, seek);
  EXPECT_EQ(r->request_id, "r-17");
  EXPECT_FALSE(foxglove::parse_playback_request(d.data(), d.size() - 1));  // id cut short
  EXPECT_FALSE(foxglove::parse_playback_request(d.data(), 17));            // header cut short
  d[0] = 7;
  EXPECT_FALSE(foxglove::parse_playback_request(d.data(), d.size()));  // no such command
  d[0] = 0;
  d[5] = 0;
  const auto p = foxglove::parse_playback_request(d.data(), d.size());
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->play);
  EXPECT_FALSE(p->seek_ns);
}
