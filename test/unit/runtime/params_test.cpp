#include <gtest/gtest.h>

#include "services/runtime/params.hpp"
#include "test/support/process.hpp"

using naostack::runtime::ParamError;
using naostack::runtime::Params;

namespace {

// The message must name the file and the key, so a user finds the mistake at start-up.
void expect_error(const std::function<void()>& f, const std::string& file, const std::string& key,
                  const std::string& what)
{
  try {
    f();
    FAIL() << "no ParamError";
  } catch (const ParamError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    EXPECT_NE(msg.find("'" + key + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(e.key(), key);
  }
}

}  // namespace

TEST(Params, ReadsNestedKeysOfEveryType)
{
  const auto p = Params::from_string(
      "grid:\n  cells: 80\n  size_m: 2.7\nname: us\nenabled: true\ncone: [90, -22.5]\nids: [a, b]\n", "t.yaml");
  EXPECT_EQ(p.get<int>("grid.cells"), 80);
  EXPECT_DOUBLE_EQ(p.get<double>("grid.size_m"), 2.7);
  EXPECT_EQ(p.get<std::string>("name"), "us");
  EXPECT_TRUE(p.get<bool>("enabled"));
  EXPECT_EQ(p.get<std::vector<double>>("cone"), (std::vector<double>{90, -22.5}));
  EXPECT_EQ(p.get<std::vector<std::string>>("ids"), (std::vector<std::string>{"a", "b"}));
  EXPECT_NO_THROW(p.check_all_used());
}

TEST(Params, WrongTypeNamesFileAndKey)
{
  const auto p = Params::from_string("grid:\n  cells: eighty\nk: [1]\nflag: maybe\n", "config/us.yaml");
  expect_error([&] { p.get<int>("grid.cells"); }, "config/us.yaml", "grid.cells", "expected an integer");
  expect_error([&] { p.get<double>("k"); }, "config/us.yaml", "k", "got a list");
  expect_error([&] { p.get<bool>("flag"); }, "config/us.yaml", "flag", "expected true or false");
}

TEST(Params, MissingKeyNamesFileAndKey)
{
  const auto p = Params::from_string("a: 1\n", "config/x.yaml");
  expect_error([&] { p.get<int>("b"); }, "config/x.yaml", "b", "missing");
}

TEST(Params, UnknownKeyIsAnErrorAfterTheNodeReadItsParameters)
{
  const auto p = Params::from_string("threshold: 10\ntreshold: 12\n", "config/x.yaml");
  EXPECT_EQ(p.get<int>("threshold"), 10);
  expect_error([&] { p.check_all_used(); }, "config/x.yaml", "treshold", "unknown key");
}

TEST(Params, OverlayChangesValuesAndRejectsKeysTheBaseLacks)
{
  naostack::test::TempDir dir;
  dir.write("base.yaml", "a: 1\nb:\n  c: 2\n");
  dir.write("ok.yaml", "b:\n  c: 5\n");
  dir.write("bad.yaml", "b:\n  d: 5\n");
  const auto p = Params::load(dir / "base.yaml", {dir / "ok.yaml"});
  EXPECT_EQ(p.get<int>("a"), 1);
  EXPECT_EQ(p.get<int>("b.c"), 5);
  expect_error([&] { Params::load(dir / "base.yaml", {dir / "bad.yaml"}); }, "bad.yaml", "b.d", "base config");
}

TEST(Params, BrokenYamlAndMissingFileAreClearErrors)
{
  try {
    Params::from_string("a: [1, 2\n", "config/broken.yaml");
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("config/broken.yaml: YAML error at line"), std::string::npos) << e.what();
  }
  try {
    Params::load("/nonexistent/naostack.yaml");
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(Params, NonFiniteAndOutOfRangeNumbersAreRejected)
{
  const auto p = Params::from_string("x: .nan\ny: 1e400\nz: -3\nw: 3000000000\n", "c.yaml");
  expect_error([&] { p.get<double>("x"); }, "c.yaml", "x", "expected a number");
  expect_error([&] { p.get<double>("y"); }, "c.yaml", "y", "expected a number");
  expect_error([&] { p.get<uint32_t>("z"); }, "c.yaml", "z", "non-negative");
  expect_error([&] { p.get<int>("w"); }, "c.yaml", "w", "out of range");
}

TEST(Params, HashDependsOnValuesOnly)
{
  const auto a = Params::from_string("a: 1\nb: 2\n", "one.yaml");
  const auto b = Params::from_string("b: 2\na: 1\n", "two.yaml");
  const auto c = Params::from_string("a: 1\nb: 3\n", "one.yaml");
  EXPECT_EQ(a.hash(), b.hash());
  EXPECT_NE(a.hash(), c.hash());
  EXPECT_EQ(a.hash().size(), 16u);
}
