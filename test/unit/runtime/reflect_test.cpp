#include <gtest/gtest.h>

#include <cmath>

#include "nao_reflect.hpp"
#include "services/runtime/topics.hpp"
#include "services/runtime/type_layout.hpp"

TEST(Reflect, EveryTopicOfTheTableHasItsType)
{
  for (const auto& t : naostack::topics::table) {
    const auto* info = nao::reflect::find_type(t.type);
    ASSERT_NE(info, nullptr) << t.name;
    EXPECT_TRUE(info->has_header) << t.type << " must start with a MessageHeader";
  }
}

TEST(Reflect, PatternFillIsDeterministicAndSeedDependent)
{
  for (const auto& info : nao::reflect::types()) {
    void* a = info.create();
    void* b = info.create();
    void* c = info.create();
    info.fill(a, 7);
    info.fill(b, 7);
    info.fill(c, 8);
    EXPECT_TRUE(info.equal(a, b)) << info.name;
    EXPECT_FALSE(info.equal(a, c)) << info.name;
    info.destroy(a);
    info.destroy(b);
    info.destroy(c);
  }
}

TEST(Reflect, JsonOfNonFiniteValuesIsValidJson)
{
  nao::SensorFrame f;
  f.sonar_m()[0] = std::nanf("");
  f.sonar_m()[1] = INFINITY;
  f.body_id("a\"b\\c\n");
  const std::string j = nao::reflect::json(f);
  EXPECT_NE(j.find("\"sonar_m\":[null,null]"), std::string::npos) << j;
  EXPECT_NE(j.find("\"body_id\":\"a\\\"b\\\\c\\u000a\""), std::string::npos) << j;
}

TEST(Reflect, LongArraysAreSummarisedUnlessAskedInFull)
{
  auto img = std::make_unique<nao::CameraImage>();
  std::string shortj;
  nao::reflect::to_json(*img, shortj, 64);
  EXPECT_NE(shortj.find("\"data\":{\"len\":614400}"), std::string::npos);
  std::string full;
  nao::reflect::to_json(*img, full, SIZE_MAX);
  EXPECT_GT(full.size(), 614400u * 2);
}

// fastddsgen calls a type plain when its last member ends at sizeof; the runtime offers it as
// plain only where its memory is its CDR encoding (services/runtime/type_layout.hpp).
TEST(TypeLayout, APlainTypeWithPaddingInsideIsNotOfferedAsPlain)
{
  // JointCommand's MessageHeader is 12 bytes in CDR and 16 in C++: its floats start at 12 there.
  const auto c = naostack::runtime::check_layout(*nao::reflect::find_type("nao::JointCommand"));
  EXPECT_TRUE(c.generated_plain);
  EXPECT_FALSE(c.same_bytes);
  EXPECT_FALSE(c.plain());
  EXPECT_GE(c.first_difference, 12u);
  EXPECT_LT(c.first_difference, 16u);
}

TEST(TypeLayout, CameraImageIsLaidOutAsItsCdrEncoding)
{
  // The one type shared by loan (the camera's 600 KB): its layout is kept equal to CDR in
  // idl/nao.idl. This fails when a field is added there that breaks it.
  const auto c = naostack::runtime::check_layout(*nao::reflect::find_type("nao::CameraImage"));
  EXPECT_TRUE(c.generated_plain);
  EXPECT_TRUE(c.same_bytes) << "memory and CDR differ from byte " << c.first_difference << " of " << c.cdr_bytes;
  EXPECT_GT(c.cdr_bytes, 614400u);
}
