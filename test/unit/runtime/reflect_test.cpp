#include <gtest/gtest.h>

#include <cmath>

#include "nao_reflect.hpp"
#include "services/runtime/topics.hpp"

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
