// The logger's own CDR layouts agree byte for byte with the generated serializer.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>
#include <memory>

#include "nao.h"
#include "naoPubSubTypes.h"
#include "services/logger/cdr_image.hpp"

using namespace naostack::logger;

namespace {
template <class T, class PS> std::vector<uint8_t> serialize(T& v)
{
  PS ps;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(ps.m_typeSize);
  EXPECT_TRUE(ps.serialize(&v, &payload));
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}
}  // namespace

TEST(CdrImage, CameraImageFieldsAndDataOffsetMatchTheGeneratedSerializer)
{
  auto img = std::make_unique<nao::CameraImage>();
  img->header().stamp_ns(123456789012345ull);
  img->header().seq(77);
  img->driver_sequence(9876543210123ull);
  img->camera(1);
  img->width(640);
  img->height(480);
  img->camera_matrix().valid(true);
  for (size_t i = 0; i < img->data().size(); ++i) img->data()[i] = static_cast<uint8_t>(i * 7 + 3);
  const auto cdr = serialize<nao::CameraImage, nao::CameraImagePubSubType>(*img);
  ASSERT_GE(cdr.size(), kCameraImageCdrBytes);
  CameraImageView v;
  const char* why = nullptr;
  ASSERT_TRUE(parse_camera_image(cdr.data(), cdr.size(), v, &why)) << why;
  EXPECT_EQ(v.stamp_ns, 123456789012345ull);
  EXPECT_EQ(v.seq, 77u);
  EXPECT_EQ(v.driver_sequence, 9876543210123ull);
  EXPECT_EQ(v.camera, 1u);
  EXPECT_EQ(v.width, 640u);
  EXPECT_EQ(v.height, 480u);
  EXPECT_EQ(0, std::memcmp(v.data, img->data().data(), img->data().size()));
  EXPECT_FALSE(parse_camera_image(cdr.data(), 1000, v, &why));
  auto be = cdr;
  be[1] = 0;
  EXPECT_FALSE(parse_camera_image(be.data(), be.size(), v, &why));
  img->width(2000);
  const auto bad = serialize<nao::CameraImage, nao::CameraImagePubSubType>(*img);
  EXPECT_FALSE(parse_camera_image(bad.data(), bad.size(), v, &why));
  img->width(640);
  img->camera(7);
  const auto bad_camera = serialize<nao::CameraImage, nao::CameraImagePubSubType>(*img);
  EXPECT_FALSE(parse_camera_image(bad_camera.data(), bad_camera.size(), v, &why));
  EXPECT_STREQ(why, "CameraImage camera is neither 0 (upper) nor 1 (lower)");
}

TEST(CdrImage, ThumbnailCdrIsWhatTheGeneratedTypeDeserializes)
{
  std::vector<uint16_t> px(2400);
  for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<uint16_t>(i * 13);
  ThumbnailMeta m{111, 5, 222, 1, 40, 60};
  std::vector<uint8_t> buf(thumbnail_cdr_bytes(px.size()));
  ASSERT_EQ(write_thumbnail_cdr(buf.data(), buf.size(), m, px.data(), px.size()), buf.size());
  EXPECT_EQ(write_thumbnail_cdr(buf.data(), buf.size() - 1, m, px.data(), px.size()), 0u);

  nao::ThumbnailPubSubType ps;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(buf.size()));
  std::memcpy(payload.data, buf.data(), buf.size());
  payload.length = static_cast<uint32_t>(buf.size());
  nao::Thumbnail t;
  ASSERT_TRUE(ps.deserialize(&payload, &t));
  EXPECT_EQ(t.header().stamp_ns(), 111u);
  EXPECT_EQ(t.header().seq(), 5u);
  EXPECT_EQ(t.image_stamp_ns(), 222u);
  EXPECT_EQ(t.camera(), 1);
  EXPECT_EQ(t.width(), 40);
  EXPECT_EQ(t.height(), 60);
  EXPECT_EQ(t.pixels(), px);
  // And the generated serializer produces the same bytes.
  const auto back = serialize<nao::Thumbnail, nao::ThumbnailPubSubType>(t);
  EXPECT_EQ(back, buf);
  ThumbnailMeta m2;
  const uint8_t* p = nullptr;
  size_t n = 0;
  ASSERT_TRUE(parse_thumbnail_cdr(buf.data(), buf.size(), m2, p, n));
  EXPECT_EQ(n, 2400u);
  EXPECT_EQ(m2.image_stamp_ns, 222u);
}
