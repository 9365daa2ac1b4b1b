#include "tools/eval_real/labels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace naostack::eval_real {

namespace {

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const
  {
    throw std::runtime_error(file + ": " + where + ": " + what);
  }
  double number(const YAML::Node& n, const std::string& where) const
  {
    if (!n || !n.IsScalar()) fail(where, "expected a number");
    try {
      const double d = n.as<double>();
      if (!std::isfinite(d)) fail(where, "not finite");
      return d;
    } catch (const YAML::Exception&) {
      fail(where, "expected a number, got '" + n.as<std::string>() + "'");
    }
  }
  std::vector<double> numbers(const YAML::Node& n, size_t count, const std::string& where) const
  {
    if (!n || !n.IsSequence() || n.size() != count)
      fail(where, "expected a list of " + std::to_string(count) + " numbers");
    std::vector<double> v;
    for (size_t i = 0; i < count; ++i) v.push_back(number(n[i], where + "[" + std::to_string(i) + "]"));
    return v;
  }
  void check_keys(const YAML::Node& n, std::initializer_list<const char*> keys, const std::string& where) const
  {
    for (const auto& kv : n) {
      const auto k = kv.first.as<std::string>();
      if (std::none_of(keys.begin(), keys.end(), [&](const char* a) { return k == a; }))
        fail(where, "unknown key '" + k + "'");
    }
  }
};

}  // namespace

LabelsFile read_labels(const std::filesystem::path& path)
{
  Ctx c{path.string()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(c.file);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(c.file + ": cannot open labels file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(c.file + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) c.fail("top level", "expected a map with set, width, height, precision_px, images");
  c.check_keys(root, {"set", "width", "height", "precision_px", "images"}, "top level");
  LabelsFile out;
  if (!root["set"] || !root["set"].IsScalar()) c.fail("set", "missing");
  out.set = root["set"].as<std::string>();
  out.width = static_cast<int>(c.number(root["width"], "width"));
  out.height = static_cast<int>(c.number(root["height"], "height"));
  out.precision_px = c.number(root["precision_px"], "precision_px");
  if (out.width <= 0 || out.height <= 0) c.fail("width/height", "must be positive");
  const YAML::Node images = root["images"];
  if (!images || !images.IsMap()) c.fail("images", "expected a map from image file name to its labels");
  for (const auto& kv : images) {
    LabelledImage li;
    li.image = kv.first.as<std::string>();
    const std::string w = "images." + li.image;
    const YAML::Node n = kv.second;
    if (!n.IsMap()) c.fail(w, "expected a map with boundary, robots, others");
    c.check_keys(n, {"boundary", "robots", "others", "note"}, w);
    const YAML::Node b = n["boundary"];
    if (!b) c.fail(w + ".boundary", "missing (a list of [x, row] points, or none)");
    if (b.IsScalar() && b.as<std::string>() == "none") {
      li.has_field = false;
    } else {
      if (!b.IsSequence() || b.size() < 2) c.fail(w + ".boundary", "expected at least two [x, row] points or none");
      for (size_t i = 0; i < b.size(); ++i) {
        const std::string wi = w + ".boundary[" + std::to_string(i) + "]";
        const auto p = c.numbers(b[i], 2, wi);
        if (p[0] < 0 || p[0] > out.width - 1 || p[1] < 0 || p[1] > out.height - 1)
          c.fail(wi, "point outside the " + std::to_string(out.width) + "x" + std::to_string(out.height) + " image");
        if (!li.boundary.points.empty() && p[0] <= li.boundary.points.back().first)
          c.fail(wi, "points must be sorted by increasing x");
        li.boundary.points.emplace_back(p[0], p[1]);
      }
    }
    if (const YAML::Node r = n["robots"]) {
      if (!r.IsSequence()) c.fail(w + ".robots", "expected a list");
      for (size_t i = 0; i < r.size(); ++i) {
        const std::string wi = w + ".robots[" + std::to_string(i) + "]";
        if (!r[i].IsMap()) c.fail(wi, "expected a map with box, foot, feet_visible");
        c.check_keys(r[i], {"box", "foot", "feet_visible", "note"}, wi);
        LabelledRobot rb;
        const auto box = c.numbers(r[i]["box"], 4, wi + ".box");
        std::copy(box.begin(), box.end(), rb.box.begin());
        if (box[0] > box[2] || box[1] > box[3]) c.fail(wi + ".box", "expected x_min, y_min, x_max, y_max");
        const auto foot = c.numbers(r[i]["foot"], 2, wi + ".foot");
        rb.foot_x = foot[0];
        rb.foot_row = foot[1];
        if (!r[i]["feet_visible"] || !r[i]["feet_visible"].IsScalar())
          c.fail(wi + ".feet_visible", "missing (true/false)");
        try {
          rb.feet_visible = r[i]["feet_visible"].as<bool>();
        } catch (const YAML::Exception&) {
          c.fail(wi + ".feet_visible", "expected true or false");
        }
        li.robots.push_back(rb);
      }
    }
    if (const YAML::Node o = n["others"]) {
      if (!o.IsSequence()) c.fail(w + ".others", "expected a list of boxes");
      for (size_t i = 0; i < o.size(); ++i) {
        const auto box = c.numbers(o[i], 4, w + ".others[" + std::to_string(i) + "]");
        li.others.push_back({box[0], box[1], box[2], box[3]});
      }
    }
    out.images.push_back(std::move(li));
  }
  if (out.images.empty()) c.fail("images", "no images");
  return out;
}

ObstacleScore score_obstacles(const LabelledImage& labels, const std::vector<std::array<double, 2>>& feet,
                              const MatchRules& rules)
{
  ObstacleScore s;
  auto near_box = [&](const std::array<double, 4>& b, double x) {
    return x >= b[0] - rules.match_x_px && x <= b[2] + rules.match_x_px;
  };
  std::vector<int> robot_of(feet.size(), -1);
  std::vector<bool> taken(labels.robots.size(), false);
  // Greedy one-to-one: pairs closest in foot row first.
  struct Pair {
    double d;
    size_t det, robot;
  };
  std::vector<Pair> pairs;
  for (size_t r = 0; r < labels.robots.size(); ++r) {
    const auto& rb = labels.robots[r];
    if (!rb.feet_visible) continue;
    ++s.robots_visible_feet;
    for (size_t d = 0; d < feet.size(); ++d) {
      const double dr = std::abs(feet[d][1] - rb.foot_row);
      if (near_box(rb.box, feet[d][0]) && dr <= rules.match_row_px) pairs.push_back({dr, d, r});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  for (const auto& p : pairs) {
    if (robot_of[p.det] >= 0 || taken[p.robot]) continue;
    robot_of[p.det] = static_cast<int>(p.robot);
    taken[p.robot] = true;
    ++s.matched;
    s.foot_row_errors.push_back(p.d);
  }
  for (size_t d = 0; d < feet.size(); ++d) {
    if (robot_of[d] >= 0) continue;
    bool neutral = false;
    // On a robot (a second detection on a matched robot, or one whose feet are hidden) or on
    // something else standing on the field: neither a hit nor a false obstacle.
    for (const auto& rb : labels.robots)
      neutral = neutral || (near_box(rb.box, feet[d][0]) && feet[d][1] >= rb.box[1] - rules.match_row_px &&
                            feet[d][1] <= rb.box[3] + rules.match_row_px);
    for (const auto& b : labels.others)
      neutral = neutral || (near_box(b, feet[d][0]) && feet[d][1] >= b[1] - rules.match_row_px &&
                            feet[d][1] <= b[3] + rules.match_row_px);
    (neutral ? s.neutral : s.false_obstacles) += 1;
  }
  return s;
}

}  // namespace naostack::eval_real
