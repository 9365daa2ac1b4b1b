#include "sim/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace naostack::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

// ---- strict YAML reading: every error names file and key path --------------------------------
class Node {
public:
  Node(YAML::Node n, std::string origin, std::string path)
      : n_(std::move(n)), origin_(std::move(origin)), path_(std::move(path))
  {}
  [[noreturn]] void fail(const std::string& what) const
  {
    throw ScenarioError(origin_ + ": " + (path_.empty() ? std::string("<top>") : path_) + ": " + what);
  }
  bool is_map() const { return n_.IsMap(); }
  // Checks that every key of this map is one of `allowed`.
  void allow(std::initializer_list<const char*> allowed) const
  {
    if (!n_.IsMap()) fail("expected a map");
    for (const auto& kv : n_) {
      const std::string k = kv.first.as<std::string>();
      bool ok = false;
      for (const char* a : allowed) ok = ok || k == a;
      if (!ok) fail("unknown key '" + k + "'");
    }
  }
  bool has(const char* key) const { return n_.IsMap() && n_[key]; }
  Node child(const char* key) const
  {
    if (!has(key)) fail(std::string("missing key '") + key + "'");
    return Node(n_[key], origin_, join(key));
  }
  template <class T> T get(const char* key) const
  {
    const Node c = child(key);
    try {
      return c.n_.as<T>();
    } catch (const YAML::Exception&) {
      c.fail(std::string("wrong type (expected ") + type_name<T>() + ")");
    }
  }
  template <class T> T get(const char* key, T fallback) const { return has(key) ? get<T>(key) : fallback; }
  size_t size() const
  {
    if (!n_.IsSequence()) fail("expected a list");
    return n_.size();
  }
  Node at(size_t i) const { return Node(n_[i], origin_, path_ + "[" + std::to_string(i) + "]"); }
  const YAML::Node& raw() const { return n_; }
  const std::string& path() const { return path_; }

private:
  std::string join(const char* key) const { return path_.empty() ? std::string(key) : path_ + "." + key; }
  template <class T> static const char* type_name()
  {
    if constexpr (std::is_same_v<T, bool>)
      return "true/false";
    else if constexpr (std::is_integral_v<T>)
      return "an integer";
    else if constexpr (std::is_floating_point_v<T>)
      return "a number";
    else
      return "a string";
  }
  YAML::Node n_;
  std::string origin_, path_;
};

Yuv parse_colour(const Node& parent, const char* key, Yuv fallback)
{
  if (!parent.has(key)) return fallback;
  const Node c = parent.child(key);
  if (c.raw().IsSequence()) {
    if (c.size() != 3) c.fail("expected [r, g, b]");
    int rgb[3];
    for (size_t i = 0; i < 3; ++i) {
      try {
        rgb[i] = c.raw()[i].as<int>();
      } catch (const YAML::Exception&) {
        c.fail("expected [r, g, b] integers 0..255");
      }
      if (rgb[i] < 0 || rgb[i] > 255) c.fail("colour components must be 0..255");
    }
    return yuv_from_rgb(rgb[0], rgb[1], rgb[2]);
  }
  const std::string name = parent.get<std::string>(key);
  static const std::pair<const char*, std::array<int, 3>> names[] =
      {{"red", {200, 30, 30}},     {"blue", {30, 60, 200}},   {"yellow", {230, 210, 30}}, {"black", {25, 25, 25}},
       {"white", {235, 235, 235}}, {"green", {30, 150, 40}},  {"orange", {250, 120, 0}},  {"purple", {130, 40, 160}},
       {"gray", {128, 128, 128}},  {"grey", {128, 128, 128}}, {"brown", {110, 70, 30}},   {"cyan", {40, 200, 220}}};
  for (const auto& [n, rgb] : names)
    if (name == n) return yuv_from_rgb(rgb[0], rgb[1], rgb[2]);
  c.fail("unknown colour '" + name +
         "' (red, blue, yellow, black, white, green, orange, purple, gray, brown, cyan or [r, g, b])");
}

Path parse_path(const Node& parent, const char* key, bool required)
{
  Path p;
  if (!parent.has(key)) {
    if (required) parent.child(key);  // throws "missing key"
    p.keys.push_back({});
    return p;
  }
  const Node list = parent.child(key);
  const size_t n = list.size();
  if (n == 0) list.fail("a path needs at least one keyframe");
  for (size_t i = 0; i < n; ++i) {
    const Node k = list.at(i);
    k.allow({"t", "x", "y", "theta"});
    Keyframe f;
    f.t = k.get<double>("t", 0.0);
    f.pose.x = k.get<double>("x");
    f.pose.y = k.get<double>("y");
    f.pose.theta = k.get<double>("theta", 0.0);
    if (!p.keys.empty() && f.t <= p.keys.back().t) k.fail("keyframe times must increase");
    p.keys.push_back(f);
  }
  return p;
}

ArmPosture parse_arms(const Node& r)
{
  const std::string a = r.get<std::string>("arms", std::string("down"));
  if (a == "down") return ArmPosture::Down;
  if (a == "forward") return ArmPosture::Forward;
  if (a == "back") return ArmPosture::Back;
  if (a == "wide") return ArmPosture::Wide;
  r.child("arms").fail("unknown arm posture '" + a + "' (down, forward, back, wide)");
}

double positive(const Node& n, const char* key, double fallback)
{
  const double v = n.get<double>(key, fallback);
  if (!(v > 0)) n.child(key).fail("must be > 0");
  return v;
}

double within(const Node& n, const char* key, double fallback, double lo, double hi)
{
  const double v = n.get<double>(key, fallback);
  if (!(v >= lo && v <= hi)) n.child(key).fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

RobotPose parse_pose(const Node& r)
{
  const std::string a = r.get<std::string>("pose");
  if (a == "standing") return RobotPose::Standing;
  if (a == "walking") return RobotPose::Walking;
  if (a == "fallen_front") return RobotPose::FallenFront;
  if (a == "fallen_back") return RobotPose::FallenBack;
  if (a == "fallen_side") return RobotPose::FallenSide;
  r.child("pose").fail("unknown pose '" + a + "' (standing, walking, fallen_front, fallen_back, fallen_side)");
}

Look parse_look(const Node& l)
{
  l.allow({"robots", "carpet", "line_wear", "light", "sun", "exposure_drift", "white_balance_drift", "jpeg", "walls",
           "people", "furniture"});
  Look k;
  k.enabled = true;
  const std::string robots = l.get<std::string>("robots", std::string("nao"));
  if (robots != "nao" && robots != "boxes") l.child("robots").fail("expected nao or boxes");
  k.nao_robots = robots == "nao";
  if (l.has("carpet")) {
    const Node c = l.child("carpet");
    c.allow({"stripe_m", "stripe_contrast", "texture"});
    k.stripe_m = within(c, "stripe_m", 0.0, 0.0, 10.0);
    k.stripe_contrast = within(c, "stripe_contrast", 0.0, 0.0, 0.5);
    k.texture = within(c, "texture", 0.0, 0.0, 0.5);
  }
  k.line_wear = within(l, "line_wear", 0.0, 0.0, 1.0);
  if (l.has("light")) {
    const Node c = l.child("light");
    c.allow({"azimuth_deg", "elevation_deg", "shadows", "self_shadow"});
    k.light_azimuth_rad = within(c, "azimuth_deg", 45.0, -360.0, 360.0) * kPi / 180;
    k.light_elevation_rad = within(c, "elevation_deg", 60.0, 10.0, 90.0) * kPi / 180;
    k.shadow_strength = within(c, "shadows", 0.0, 0.0, 0.9);
    k.self_shadow = within(c, "self_shadow", 0.0, 0.0, 0.9);
  }
  if (l.has("sun")) {
    const Node list = l.child("sun");
    for (size_t i = 0; i < list.size(); ++i) {
      const Node b = list.at(i);
      b.allow({"x", "y", "theta", "length", "width", "gain"});
      SunPatch p;
      p.pose = {b.get<double>("x"), b.get<double>("y"), b.get<double>("theta", 0.0)};
      p.length = positive(b, "length", 2.0);
      p.width = positive(b, "width", 1.0);
      p.gain = within(b, "gain", 0.6, 0.0, 3.0);
      k.sun.push_back(p);
    }
  }
  auto drift = [&](const char* key, double& amp, double& period, double max) {
    if (!l.has(key)) return;
    const Node c = l.child(key);
    c.allow({"amplitude", "period_s"});
    amp = within(c, "amplitude", 0.0, 0.0, max);
    period = positive(c, "period_s", period);
  };
  drift("exposure_drift", k.exposure_drift, k.exposure_period_s, 0.9);
  drift("white_balance_drift", k.white_balance_drift, k.white_balance_period_s, 40.0);
  if (l.has("jpeg")) {
    const Node c = l.child("jpeg");
    c.allow({"step"});
    k.jpeg_step = within(c, "step", 4.0, 0.0, 32.0);
  }
  if (l.has("walls")) {
    k.walls_set = true;
    k.walls = parse_colour(l, "walls", {});
  }
  k.people = static_cast<int>(within(l, "people", 0.0, 0.0, 60.0));
  k.furniture = l.get<bool>("furniture", false);
  return k;
}

Eigen::Vector2d field_local(const FieldPlacement& f, const Eigen::Vector2d& world)
{
  return f.pose.to_robot(world);
}

bool on_line(const FieldDims& d, double x, double y)
{
  const double hw = d.line_width / 2;
  const double ax = std::abs(x), ay = std::abs(y);
  const double hl = d.length / 2, hwid = d.width / 2;
  if (std::abs(ax - hl) <= hw && ay <= hwid + hw) return true;  // goal lines
  if (std::abs(ay - hwid) <= hw && ax <= hl + hw) return true;  // side lines
  if (ax <= hw && ay <= hwid) return true;                      // halfway line
  const double r = std::hypot(x, y);
  if (std::abs(r - d.centre_circle_diameter / 2) <= hw) return true;  // centre circle
  if (ay <= hw && ax <= 0.05) return true;                            // centre mark
  const double pa = hl - d.penalty_area_length, pw = d.penalty_area_width / 2;
  if (std::abs(ax - pa) <= hw && ay <= pw + hw) return true;
  if (std::abs(ay - pw) <= hw && ax >= pa - hw && ax <= hl) return true;
  const double ga = hl - d.goal_area_length, gw = d.goal_area_width / 2;
  if (std::abs(ax - ga) <= hw && ay <= gw + hw) return true;
  if (std::abs(ay - gw) <= hw && ax >= ga - hw && ax <= hl) return true;
  const double pm = hl - d.penalty_mark_distance;  // penalty marks (crosses)
  if ((std::abs(ax - pm) <= 0.05 && ay <= hw) || (std::abs(ax - pm) <= hw && ay <= 0.05)) return true;
  return false;
}

void add_box(std::vector<Solid>& out, const Pose2& base, double lx, double ly, double lz, double hx, double hy,
             double hz, Yuv colour, int32_t obstacle = -1)
{
  Solid s;
  s.kind = Solid::Box;
  const Eigen::Vector2d c = base.to_field({lx, ly});
  s.centre = {c.x(), c.y(), lz};
  s.half = {hx, hy, hz};
  s.rot = geometry::rot_z(base.theta);
  s.colour = colour;
  s.obstacle = obstacle;
  out.push_back(s);
}

// Distance along a cone (apex at origin, axis +x, half opening `half`) to a circle (centre c,
// radius r), or -1 if the circle is outside the cone.
double cone_distance(const Eigen::Vector2d& c, double r, double half)
{
  const double dc = c.norm();
  if (dc <= r) return 0.0;
  double best = -1;
  if (std::abs(std::atan2(c.y(), c.x())) <= half) best = dc - r;
  for (double sgn : {-1.0, 1.0}) {
    const Eigen::Vector2d e(std::cos(sgn * half), std::sin(sgn * half));
    const double s = c.dot(e);
    if (s <= 0) continue;
    const double perp2 = (c - s * e).squaredNorm();
    if (perp2 > r * r) continue;
    const double d = s - std::sqrt(r * r - perp2);
    if (best < 0 || d < best) best = d;
  }
  return best;
}
// Our robot's arm joints for a posture (LoLA joint order; the left arm's roll is positive outwards).
// Shoulder pitch and roll (left arm) of a posture.
std::array<float, 2> arm_angles(ArmPosture a)
{
  switch (a) {
    case ArmPosture::Down:  // standing_joint_angles()
      break;
    case ArmPosture::Forward:  // held in front of the chest (goalkeeper, carrying, arm in front)
      return {0.35f, 0.05f};
    case ArmPosture::Back:
      return {2.0f, 0.10f};
    case ArmPosture::Wide:
      return {1.40f, 1.20f};
  }
  return {1.50f, 0.15f};
}
void set_arms(ArmPosture a, geometry::JointAngles& j)
{
  using namespace geometry;
  const auto [pitch, roll] = arm_angles(a);
  j[LShoulderPitch] = j[RShoulderPitch] = pitch;
  j[LShoulderRoll] = roll;
  j[RShoulderRoll] = -roll;
}

// Torso-frame points along one arm (straight from the shoulder to the hand; the elbow is not
// modelled), NAO V6 dimensions: shoulder 98 mm to the side, 100 mm above the torso origin, upper
// arm 105 mm, lower arm and hand 114 mm.
constexpr int kArmPoints = 6;
void arm_points(const geometry::JointAngles& j, bool left, std::array<Eigen::Vector3d, kArmPoints>& out)
{
  const double pitch = j[left ? geometry::LShoulderPitch : geometry::RShoulderPitch];
  const double roll = j[left ? geometry::LShoulderRoll : geometry::RShoulderRoll];
  const Eigen::Vector3d shoulder(0, left ? 0.098 : -0.098, 0.100);
  const Eigen::Vector3d dir(std::cos(pitch) * std::cos(roll), std::sin(roll), -std::sin(pitch) * std::cos(roll));
  for (int k = 0; k < kArmPoints; ++k) out[static_cast<size_t>(k)] = shoulder + (0.07 + 0.03 * k) * dir;
}

// Places body parts given in a body frame (x forward, y left, z up, origin on the ground) into the
// world: the NAO model and the people beyond the border.
struct BodyPlacer {
  Eigen::Matrix3d rot;
  Eigen::Vector3d origin;
  int32_t obstacle;
  std::vector<Solid>& out;
  void part(Solid::Kind kind, const Eigen::Vector3d& c, const Eigen::Vector3d& half, const Eigen::Matrix3d& local,
            Yuv colour) const
  {
    Solid s;
    s.kind = kind;
    s.centre = rot * c + origin;
    s.half = half;
    s.rot = rot * local;
    s.colour = colour;
    s.obstacle = obstacle;
    s.casts_shadow = true;
    out.push_back(s);
  }
  void blob(const Eigen::Vector3d& c, const Eigen::Vector3d& half, Yuv colour) const
  {
    part(Solid::Ellipsoid, c, half, Eigen::Matrix3d::Identity(), colour);
  }
  // A limb from a to b, radius r: an ellipsoid along the segment, its ends rounded past a and b.
  void limb(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, Yuv colour) const
  {
    const Eigen::Vector3d d = b - a;
    const Eigen::Matrix3d local = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
    part(Solid::Ellipsoid, (a + b) / 2, {r, r, d.norm() / 2 + 0.3 * r}, local, colour);
  }
};

// Lowest point of a solid (z of its axis-aligned bounding box's bottom).
double solid_bottom(const Solid& s)
{
  double ext = 0;
  for (int j = 0; j < 3; ++j) {
    const double v = s.rot(2, j) * s.half(j);
    ext += s.kind == Solid::Box ? std::abs(v) : v * v;
  }
  return s.centre.z() - (s.kind == Solid::Box ? ext : std::sqrt(ext));
}
}  // namespace

Yuv yuv_from_rgb(int r, int g, int b)
{
  auto c = [](double x) { return static_cast<uint8_t>(std::clamp(std::lround(x), 0L, 255L)); };
  return {c(0.299 * r + 0.587 * g + 0.114 * b), c(128 - 0.168736 * r - 0.331264 * g + 0.5 * b),
          c(128 + 0.5 * r - 0.418688 * g - 0.081312 * b)};
}

const std::array<std::array<int, 3>, 8>& shirt_colours()
{
  static const std::array<std::array<int, 3>, 8> c{{{200, 40, 40},
                                                    {40, 40, 160},
                                                    {230, 230, 230},
                                                    {30, 30, 30},
                                                    {240, 200, 40},
                                                    {60, 140, 60},
                                                    {120, 60, 140},
                                                    {250, 130, 30}}};
  return c;
}

const std::array<std::array<int, 3>, 3>& skin_colours()
{
  static const std::array<std::array<int, 3>, 3> c{{{225, 180, 150}, {160, 110, 80}, {95, 65, 45}}};
  return c;
}

bool FieldPlacement::inside_carpet(const Eigen::Vector2d& world) const
{
  const Eigen::Vector2d p = pose.to_robot(world);
  return std::abs(p.x()) <= dims.carpet_half_length() && std::abs(p.y()) <= dims.carpet_half_width();
}

Pose2 Path::at(double t) const
{
  if (keys.empty()) return {};
  if (keys.size() == 1) return keys.front().pose;
  const double t0 = keys.front().t, t1 = keys.back().t;
  if (loop && t1 > t0) t = t0 + std::fmod(std::max(0.0, t - t0), t1 - t0);
  if (t <= t0) return keys.front().pose;
  if (t >= t1) return keys.back().pose;
  const auto it = std::upper_bound(keys.begin(), keys.end(), t, [](double v, const Keyframe& k) { return v < k.t; });
  const Keyframe& b = *it;
  const Keyframe& a = *(it - 1);
  const double s = (t - a.t) / (b.t - a.t);
  return {a.pose.x + s * (b.pose.x - a.pose.x), a.pose.y + s * (b.pose.y - a.pose.y),
          geometry::normalize_angle(a.pose.theta + s * geometry::normalize_angle(b.pose.theta - a.pose.theta))};
}

Pose2 Path::velocity(double t) const
{
  constexpr double dt = 1e-3;
  const Pose2 a = at(t - dt), b = at(t + dt);
  const Eigen::Vector2d rel = a.to_robot({b.x, b.y});
  return {rel.x() / (2 * dt), rel.y() / (2 * dt), geometry::normalize_angle(b.theta - a.theta) / (2 * dt)};
}

Scenario parse_scenario(const std::string& yaml, const std::string& origin)
{
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": YAML error: " + e.what());
  }
  const Node top(root, origin, "");
  top.allow({"name", "description", "seed", "duration_s", "field", "neighbour", "venue", "lighting", "motion_blur",
             "exposure_s", "robot", "robots", "ball", "boards", "look"});
  Scenario s;
  s.file = origin;
  s.name = top.get<std::string>("name");
  s.seed = top.get<uint64_t>("seed");
  s.duration_s = positive(top, "duration_s", 30.0);
  if (top.has("field")) {
    const Node f = top.child("field");
    f.allow({"length", "width", "border", "line_width", "centre_circle_diameter", "penalty_area_length",
             "penalty_area_width", "goal_area_length", "goal_area_width", "penalty_mark_distance", "goal_width",
             "goal_height", "goal_post_diameter", "goal_depth"});
    FieldDims& d = s.field;
    d.length = positive(f, "length", d.length);
    d.width = positive(f, "width", d.width);
    d.border = positive(f, "border", d.border);
    d.line_width = positive(f, "line_width", d.line_width);
    d.centre_circle_diameter = positive(f, "centre_circle_diameter", d.centre_circle_diameter);
    d.penalty_area_length = positive(f, "penalty_area_length", d.penalty_area_length);
    d.penalty_area_width = positive(f, "penalty_area_width", d.penalty_area_width);
    d.goal_area_length = positive(f, "goal_area_length", d.goal_area_length);
    d.goal_area_width = positive(f, "goal_area_width", d.goal_area_width);
    d.penalty_mark_distance = positive(f, "penalty_mark_distance", d.penalty_mark_distance);
    d.goal_width = positive(f, "goal_width", d.goal_width);
    d.goal_height = positive(f, "goal_height", d.goal_height);
    d.goal_post_diameter = positive(f, "goal_post_diameter", d.goal_post_diameter);
    d.goal_depth = positive(f, "goal_depth", d.goal_depth);
  }
  if (top.has("neighbour")) {
    const Node n = top.child("neighbour");
    n.allow({"side", "gap_m", "barrier", "barrier_height_m"});
    s.neighbour.enabled = true;
    const std::string side = n.get<std::string>("side");
    if (side == "left")
      s.neighbour.side = 'l';
    else if (side == "right")
      s.neighbour.side = 'r';
    else if (side == "front")
      s.neighbour.side = 'f';
    else if (side == "back")
      s.neighbour.side = 'b';
    else
      n.child("side").fail("expected left, right, front or back");
    s.neighbour.gap_m = n.get<double>("gap_m");
    if (s.neighbour.gap_m < 0) n.child("gap_m").fail("must be >= 0");
    s.neighbour.barrier = n.get<bool>("barrier", false);
    s.neighbour.barrier_height_m = positive(n, "barrier_height_m", 0.3);
  }
  if (top.has("venue")) {
    const Node v = top.child("venue");
    v.allow({"margin_m", "height_m", "crowd"});
    s.venue_margin_m = positive(v, "margin_m", s.venue_margin_m);
    s.venue_height_m = positive(v, "height_m", s.venue_height_m);
    s.crowd = v.get<bool>("crowd", true);
  }
  if (top.has("lighting")) {
    const Node l = top.child("lighting");
    l.allow({"brightness", "variation", "period_s", "noise_sigma", "white_balance_u", "white_balance_v"});
    s.lighting.brightness = positive(l, "brightness", 1.0);
    s.lighting.variation = l.get<double>("variation", 0.0);
    if (s.lighting.variation < 0 || s.lighting.variation >= 1) l.child("variation").fail("must be in [0, 1)");
    s.lighting.period_s = positive(l, "period_s", 10.0);
    s.lighting.noise_sigma = l.get<double>("noise_sigma", 2.0);
    if (s.lighting.noise_sigma < 0 || s.lighting.noise_sigma > 50) l.child("noise_sigma").fail("must be in [0, 50]");
    s.lighting.white_balance_u = l.get<double>("white_balance_u", 0.0);
    s.lighting.white_balance_v = l.get<double>("white_balance_v", 0.0);
  }
  s.motion_blur = top.get<bool>("motion_blur", false);
  s.exposure_s = positive(top, "exposure_s", 0.01);
  const Node r = top.child("robot");
  r.allow({"path", "loop", "head", "sway_rad", "pitch_rad", "pitch_sway_rad", "arms", "fall"});
  s.robot_path = parse_path(r, "path", true);
  s.robot_path.loop = r.get<bool>("loop", false);
  s.sway_rad = r.get<double>("sway_rad", 0.0);
  s.pitch_rad = r.get<double>("pitch_rad", 0.0);
  if (std::abs(s.pitch_rad) > 0.5) r.child("pitch_rad").fail("a standing or walking torso pitch within +-0.5 rad");
  s.pitch_sway_rad = r.get<double>("pitch_sway_rad", 0.0);
  if (std::abs(s.pitch_sway_rad) > 0.2) r.child("pitch_sway_rad").fail("must be within +-0.2 rad");
  s.arms = parse_arms(r);
  if (r.has("fall")) {
    const Node f = r.child("fall");
    f.allow({"t", "direction", "duration_s"});
    s.fall.enabled = true;
    s.fall.t = f.get<double>("t");
    if (s.fall.t < 0) f.child("t").fail("must be >= 0");
    const std::string dir = f.get<std::string>("direction");
    if (dir != "forward" && dir != "backward" && dir != "left" && dir != "right")
      f.child("direction").fail("expected forward, backward, left or right");
    s.fall.direction = dir[0];
    s.fall.duration_s = positive(f, "duration_s", 0.8);
  }
  if (r.has("head")) {
    const Node h = r.child("head");
    h.allow(
        {"yaw_offset_rad", "yaw_amplitude_rad", "yaw_period_s", "pitch_rad", "pitch_amplitude_rad", "pitch_period_s"});
    s.head.yaw_offset_rad = h.get<double>("yaw_offset_rad", 0.0);
    s.head.yaw_amplitude_rad = h.get<double>("yaw_amplitude_rad", 0.0);
    s.head.yaw_period_s = positive(h, "yaw_period_s", 4.0);
    s.head.pitch_rad = h.get<double>("pitch_rad", 0.0);
    s.head.pitch_amplitude_rad = h.get<double>("pitch_amplitude_rad", 0.0);
    s.head.pitch_period_s = positive(h, "pitch_period_s", 3.0);
    // NAO V6 head limits: yaw +-2.08 rad, pitch -0.67..0.51 rad.
    if (std::abs(s.head.yaw_offset_rad) + std::abs(s.head.yaw_amplitude_rad) > 2.0857)
      h.fail("head yaw beyond the NAO's +-2.0857 rad");
    if (s.head.pitch_rad - std::abs(s.head.pitch_amplitude_rad) < -0.672 ||
        s.head.pitch_rad + std::abs(s.head.pitch_amplitude_rad) > 0.515)
      h.fail("head pitch beyond the NAO's -0.672..0.515 rad");
  }
  if (top.has("robots")) {
    const Node list = top.child("robots");
    std::set<uint32_t> ids;
    for (size_t i = 0; i < list.size(); ++i) {
      const Node o = list.at(i);
      o.allow({"id", "jersey", "arms", "path", "loop", "pose"});
      RobotSpec spec;
      spec.id = o.get<uint32_t>("id");
      if (!ids.insert(spec.id).second) o.child("id").fail("duplicate robot id " + std::to_string(spec.id));
      spec.jersey = parse_colour(o, "jersey", yuv_from_rgb(30, 60, 200));
      spec.arms = parse_arms(o);
      spec.path = parse_path(o, "path", true);
      spec.path.loop = o.get<bool>("loop", false);
      if (o.has("pose")) {
        spec.posture_given = true;
        spec.posture = parse_pose(o);
      }
      s.robots.push_back(std::move(spec));
    }
    if (s.robots.size() > 32) list.fail("at most 32 robots (nao::GroundTruth bound)");
  }
  if (top.has("ball")) {
    const Node b = top.child("ball");
    b.allow({"path", "loop"});
    s.ball_path = parse_path(b, "path", true);
    s.ball_path.loop = b.get<bool>("loop", false);
  } else {
    s.ball_path.keys.push_back({0, {0, 0, 0}});
  }
  if (top.has("boards")) {
    const Node list = top.child("boards");
    for (size_t i = 0; i < list.size(); ++i) {
      const Node b = list.at(i);
      b.allow({"x", "y", "theta", "width", "height", "elevation", "colour"});
      Board bd;
      bd.pose = {b.get<double>("x"), b.get<double>("y"), b.get<double>("theta", 0.0)};
      bd.width = positive(b, "width", 2.0);
      bd.height = positive(b, "height", 0.5);
      bd.elevation = b.get<double>("elevation", 0.0);
      bd.colour = parse_colour(b, "colour", yuv_from_rgb(250, 120, 0));
      s.boards.push_back(bd);
    }
  }
  if (top.has("look")) s.look = parse_look(top.child("look"));
  return s;
}

Scenario load_scenario(const std::filesystem::path& file)
{
  std::ifstream in(file);
  if (!in) throw ScenarioError(file.string() + ": cannot read the scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), file.string());
}

World::World(Scenario scenario) : scenario_(std::move(scenario))
{
  own_.dims = scenario_.field;
  own_.pose = {0, 0, 0};
  fields_.push_back(own_);
  Eigen::Vector2d lo(-own_.dims.carpet_half_length(), -own_.dims.carpet_half_width());
  Eigen::Vector2d hi = -lo;
  if (scenario_.neighbour.enabled) {
    // The neighbouring field has the same dimensions, parallel, its carpet gap_m from ours.
    FieldPlacement n;
    n.dims = scenario_.field;
    const double g = scenario_.neighbour.gap_m;
    const double hl = n.dims.carpet_half_length(), hw = n.dims.carpet_half_width();
    switch (scenario_.neighbour.side) {
      case 'l':
        n.pose = {0, 2 * hw + g, 0};
        break;
      case 'r':
        n.pose = {0, -(2 * hw + g), 0};
        break;
      case 'f':
        n.pose = {2 * hl + g, 0, 0};
        break;
      default:
        n.pose = {-(2 * hl + g), 0, 0};
        break;
    }
    fields_.push_back(n);
    lo = lo.cwiseMin(Eigen::Vector2d(n.pose.x - hl, n.pose.y - hw));
    hi = hi.cwiseMax(Eigen::Vector2d(n.pose.x + hl, n.pose.y + hw));
  }
  room_min_ = lo.array() - scenario_.venue_margin_m;
  room_max_ = hi.array() + scenario_.venue_margin_m;
  build_labels();
  place_people();
}

void World::place_people()
{
  // Seeded places along the own carpet's edge, 0.3-1.5 m beyond it (not on the carpet: they are no
  // obstacles of the ground truth), facing the field; heights 1.6-1.9 m.
  const Look& k = scenario_.look;
  const double hl = own_.dims.carpet_half_length(), hw = own_.dims.carpet_half_width();
  const auto& shirts = shirt_colours();
  const auto& skins = skin_colours();
  const uint64_t seed = scenario_.seed ^ 0x9e0b1eULL;
  for (int i = 0; i < k.people; ++i) {
    const auto u = [&](uint64_t salt) { return hash_uniform(seed ^ salt, static_cast<uint64_t>(i)); };
    const double perimeter = 4 * (hl + hw);
    double s = u(1) * perimeter;
    const double off = 0.3 + 1.2 * u(2);
    Pose2 p;
    if (s < 2 * hl)
      p = {-hl + s, -hw - off, kPi / 2};
    else if ((s -= 2 * hl) < 2 * hw)
      p = {hl + off, -hw + s, kPi};
    else if ((s -= 2 * hw) < 2 * hl)
      p = {hl - s, hw + off, -kPi / 2};
    else
      p = {-hl - off, hw - (s - 2 * hl), 0};
    if (p.x < room_min_.x() + 0.3 || p.x > room_max_.x() - 0.3 || p.y < room_min_.y() + 0.3 ||
        p.y > room_max_.y() - 0.3)
      continue;
    bool on_a_carpet = false;
    for (const FieldPlacement& f : fields_) on_a_carpet = on_a_carpet || f.inside_carpet({p.x, p.y});
    if (on_a_carpet) continue;  // a neighbouring field's carpet: no people there
    p.theta += (u(3) - 0.5) * 1.2;
    Person q;
    q.pose = p;
    q.height_m = 1.6 + 0.3 * u(4);
    const auto& sh = shirts[static_cast<size_t>(u(5) * 8) % 8];
    const auto& sk = skins[static_cast<size_t>(u(6) * 3) % 3];
    q.shirt = yuv_from_rgb(sh[0], sh[1], sh[2]);
    q.skin = yuv_from_rgb(sk[0], sk[1], sk[2]);
    q.trousers = u(7) < 0.5 ? yuv_from_rgb(50, 50, 70) : yuv_from_rgb(110, 100, 85);
    people_.push_back(q);
  }
}

World::Label World::label_at(const Eigen::Vector2d& w) const
{
  for (size_t i = 0; i < fields_.size(); ++i) {
    const FieldPlacement& f = fields_[i];
    const Eigen::Vector2d p = field_local(f, w);
    if (std::abs(p.x()) > f.dims.carpet_half_length() || std::abs(p.y()) > f.dims.carpet_half_width()) continue;
    const bool line = on_line(f.dims, p.x(), p.y());
    if (i == 0) return line ? Line : Carpet;
    return line ? NeighbourLine : NeighbourCarpet;
  }
  return Floor;
}

void World::build_labels()
{
  cols_ = static_cast<int>(std::ceil((room_max_.x() - room_min_.x()) / res_));
  rows_ = static_cast<int>(std::ceil((room_max_.y() - room_min_.y()) / res_));
  labels_.assign(static_cast<size_t>(cols_) * static_cast<size_t>(rows_), Floor);
  for (int r = 0; r < rows_; ++r) {
    const double y = room_min_.y() + (r + 0.5) * res_;
    for (int c = 0; c < cols_; ++c) {
      const double x = room_min_.x() + (c + 0.5) * res_;
      labels_[static_cast<size_t>(r) * static_cast<size_t>(cols_) + static_cast<size_t>(c)] = label_at({x, y});
    }
  }
}

void World::at(double t, WorldState& out) const
{
  const Scenario& s = scenario_;
  out.t = t;
  out.robot = s.robot_path.at(t);
  out.robot_velocity = s.robot_path.velocity(t);
  out.joints = geometry::standing_joint_angles();
  const double wy = 2 * kPi / s.head.yaw_period_s, wp = 2 * kPi / s.head.pitch_period_s;
  out.joints[geometry::HeadYaw] =
      static_cast<float>(s.head.yaw_offset_rad + s.head.yaw_amplitude_rad * std::sin(wy * t));
  out.joints[geometry::HeadPitch] =
      static_cast<float>(s.head.pitch_rad + s.head.pitch_amplitude_rad * std::sin(wp * t));
  out.head_yaw_rate = s.head.yaw_amplitude_rad * wy * std::cos(wy * t);
  // Walking: the torso sways sideways at the step frequency (2 Hz, one step per 0.25 s each side).
  const double speed = std::hypot(out.robot_velocity.x, out.robot_velocity.y);
  out.torso_angle_x = speed > 0.01 ? s.sway_rad * std::sin(2 * kPi * 2.0 * t) : 0.0;
  out.torso_angle_y = s.pitch_rad + (speed > 0.01 ? s.pitch_sway_rad * std::cos(2 * kPi * 2.0 * t) : 0.0);
  set_arms(s.arms, out.joints);
  if (s.fall.enabled && t > s.fall.t) {
    // Tipping over: eased from the posture at t to lying (+-pi/2), as a fall speeds up.
    const double p = std::min(1.0, (t - s.fall.t) / s.fall.duration_s);
    const double w = (1 - std::cos(kPi * p)) / 2;
    double& a = s.fall.direction == 'f' || s.fall.direction == 'b' ? out.torso_angle_y : out.torso_angle_x;
    const double target = s.fall.direction == 'f' || s.fall.direction == 'r' ? kPi / 2 : -kPi / 2;
    a += w * (target - a);
  }
  out.obstacles.resize(s.robots.size());
  for (size_t i = 0; i < s.robots.size(); ++i) {
    const RobotSpec& r = s.robots[i];
    ObstacleState& o = out.obstacles[i];
    o = {r.id, r.path.at(t), r.arms, r.jersey};
    if (r.posture_given) {
      o.posture = r.posture;
    } else {
      const Pose2 v = r.path.velocity(t);
      o.posture = std::hypot(v.x, v.y) > 0.02 || std::abs(v.theta) > 0.1 ? RobotPose::Walking : RobotPose::Standing;
    }
    o.step_phase = 2 * kPi * 2.0 * t + static_cast<double>(r.id);  // 2 Hz steps like ours
  }
  const Pose2 b = s.ball_path.at(t);
  out.ball = {b.x, b.y};
  out.brightness = s.lighting.brightness * (1.0 + s.lighting.variation * std::sin(2 * kPi * t / s.lighting.period_s));
  out.white_balance_u = s.lighting.white_balance_u;
  out.white_balance_v = s.lighting.white_balance_v;
  const Look& k = s.look;
  if (k.exposure_drift > 0) {
    // Auto exposure hunting: two incommensurate sines with seeded phases.
    const double p1 = 2 * kPi * hash_uniform(s.seed ^ 0xe1ULL, 0), p2 = 2 * kPi * hash_uniform(s.seed ^ 0xe1ULL, 1);
    const double w = 2 * kPi / k.exposure_period_s;
    out.brightness *= 1.0 + k.exposure_drift * (0.65 * std::sin(w * t + p1) + 0.35 * std::sin(2.7 * w * t + p2));
  }
  if (k.white_balance_drift > 0) {
    const double p1 = 2 * kPi * hash_uniform(s.seed ^ 0xb1ULL, 0), p2 = 2 * kPi * hash_uniform(s.seed ^ 0xb1ULL, 1);
    const double w = 2 * kPi / k.white_balance_period_s;
    out.white_balance_u += k.white_balance_drift * std::sin(w * t + p1);
    out.white_balance_v += k.white_balance_drift * std::sin(1.3 * w * t + p2);
  }
}

void World::solids(const WorldState& s, std::vector<Solid>& out) const
{
  out.clear();
  const Yuv white = yuv_from_rgb(235, 235, 235), grey = yuv_from_rgb(120, 120, 125), net = yuv_from_rgb(170, 170, 170);
  for (const FieldPlacement& f : fields_) {
    const FieldDims& d = f.dims;
    const double pr = d.goal_post_diameter / 2;
    for (double side : {-1.0, 1.0}) {
      const Pose2 g = f.pose * Pose2{side * (d.length / 2 + pr), 0, side > 0 ? 0 : kPi};
      const double py = d.goal_width / 2 + pr;
      add_box(out, g, 0, py, d.goal_height / 2, pr, pr, d.goal_height / 2, white);
      add_box(out, g, 0, -py, d.goal_height / 2, pr, pr, d.goal_height / 2, white);
      add_box(out, g, 0, 0, d.goal_height - pr, pr, py + pr, pr, white);                       // crossbar
      add_box(out, g, d.goal_depth, 0, d.goal_height / 2, 0.005, py, d.goal_height / 2, net);  // net
      add_box(out, g, d.goal_depth / 2, py, d.goal_height - 0.02, d.goal_depth / 2, 0.005, 0.02, white);
      add_box(out, g, d.goal_depth / 2, -py, d.goal_height - 0.02, d.goal_depth / 2, 0.005, 0.02, white);
    }
  }
  if (scenario_.neighbour.enabled && scenario_.neighbour.barrier) {
    const FieldPlacement& n = fields_[1];
    const double h = scenario_.neighbour.barrier_height_m;
    const Eigen::Vector2d mid = (Eigen::Vector2d(n.pose.x, n.pose.y)) / 2;
    const bool along_x = scenario_.neighbour.side == 'l' || scenario_.neighbour.side == 'r';
    const double len = along_x ? 2 * own_.dims.carpet_half_length() : 2 * own_.dims.carpet_half_width();
    add_box(out, {mid.x(), mid.y(), along_x ? 0.0 : kPi / 2}, 0, 0, h / 2, len / 2, 0.03, h / 2,
            yuv_from_rgb(40, 40, 45));
  }
  for (const Board& b : scenario_.boards)
    add_box(out, b.pose, 0, 0, b.elevation + b.height / 2, 0.01, b.width / 2, b.height / 2, b.colour);
  const Look& look = scenario_.look;
  if (look.enabled) {
    for (Solid& sd : out) sd.casts_shadow = sd.half.x() > 0.008;  // goals and boards, not the net
    for (const Person& p : people_) add_person(p, out);
    if (look.furniture) add_furniture(out);
  }
  // Robots as simple solids (NAO: 0.574 m tall, white and grey shell, jersey over the torso).
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const ObstacleState& o = s.obstacles[i];
    const auto k = static_cast<int32_t>(i);
    if (look.nao_robots) {
      add_nao(o, k, out);
      continue;
    }
    const Pose2& p = o.pose;
    for (double sy : {-1.0, 1.0}) {
      add_box(out, p, 0.02, sy * 0.055, 0.025, 0.08, 0.045, 0.025, white, k);                // foot
      add_box(out, p, 0.0, sy * 0.055, 0.18, 0.045, 0.04, 0.13, sy > 0 ? white : white, k);  // leg
      add_box(out, p, 0.0, sy * 0.055, 0.17, 0.047, 0.042, 0.03, grey, k);                   // knee joint
      switch (o.arms) {
        case ArmPosture::Down:
          add_box(out, p, 0.0, sy * 0.125, 0.34, 0.035, 0.03, 0.11, white, k);
          break;
        case ArmPosture::Forward:
          add_box(out, p, 0.11, sy * 0.11, 0.42, 0.11, 0.03, 0.03, white, k);
          break;
        case ArmPosture::Back:
          add_box(out, p, -0.09, sy * 0.07, 0.36, 0.03, 0.03, 0.10, white, k);
          break;
        case ArmPosture::Wide:
          add_box(out, p, 0.0, sy * 0.22, 0.43, 0.03, 0.11, 0.03, white, k);
          break;
      }
    }
    add_box(out, p, 0.0, 0.0, 0.38, 0.055, 0.1, 0.085, o.jersey, k);  // torso with jersey
    add_box(out, p, 0.0, 0.0, 0.30, 0.05, 0.09, 0.015, grey, k);      // hip
    add_box(out, p, 0.0, 0.0, 0.515, 0.065, 0.07, 0.059, white, k);   // head
    add_box(out, p, 0.06, 0.0, 0.52, 0.008, 0.055, 0.025, grey, k);   // face
  }
  Solid ball;
  ball.kind = Solid::Sphere;
  ball.centre = {s.ball.x(), s.ball.y(), 0.05};
  ball.half = {0.05, 0.05, 0.05};
  ball.colour = white;
  ball.pattern = 1;
  ball.casts_shadow = look.enabled;
  out.push_back(ball);
}

void World::add_nao(const ObstacleState& o, int32_t index, std::vector<Solid>& out) const
{
  // A NAO V6 of ellipsoids (feet boxes), body frame on the ground under its torso: legs 0.26 m to
  // the hip (thigh 100 mm, tibia 103 mm, foot 45 mm), torso to 0.455 m, head to 0.574 m, shoulders
  // 98 mm to the side at 0.43 m, upper arm 105 mm, lower arm and hand 114 mm. White shell, grey
  // joints and pelvis, the jersey over the torso.
  const Yuv white = yuv_from_rgb(228, 228, 226), grey = yuv_from_rgb(125, 127, 132), face = yuv_from_rgb(62, 62, 70);
  const size_t first = out.size();
  const bool fallen =
      o.posture == RobotPose::FallenFront || o.posture == RobotPose::FallenBack || o.posture == RobotPose::FallenSide;
  Eigen::Matrix3d body = Eigen::Matrix3d::Identity();
  if (o.posture == RobotPose::FallenFront) body = geometry::rot_y(kPi / 2);  // head forward, face down
  if (o.posture == RobotPose::FallenBack) body = geometry::rot_y(-kPi / 2);  // head back, face up
  if (o.posture == RobotPose::FallenSide) body = geometry::rot_x(kPi / 2);   // head to its right
  const Eigen::Matrix3d yaw = geometry::rot_z(o.pose.theta);
  const Eigen::Vector3d mid(0, 0, fallen ? 0.287 : 0.0);  // a fallen body turns about its middle
  const BodyPlacer b{yaw * body, Eigen::Vector3d(o.pose.x, o.pose.y, 0) - yaw * body * mid, index, out};
  // Casters of the self-shadow first: torso, head, pelvis.
  b.blob({0, 0, 0.36}, {0.065, 0.095, 0.095}, o.jersey);
  b.blob({0, 0, 0.515}, {0.068, 0.066, 0.06}, white);
  b.blob({0, 0, 0.265}, {0.05, 0.085, 0.04}, grey);
  const size_t casters = out.size();
  b.blob({0.047, 0, 0.51}, {0.028, 0.05, 0.03}, face);
  b.blob({0, 0, 0.46}, {0.025, 0.025, 0.02}, grey);
  const double swing = o.posture == RobotPose::Walking ? 0.22 * std::sin(o.step_phase) : 0.0;
  // A fallen robot's arms lie along its body unless spread wide (then flat on the floor, front or
  // back), its feet stretched along the legs: it lies on its torso, head and arms.
  const bool side = o.posture == RobotPose::FallenSide;
  const auto [arm_pitch, arm_roll] =
      arm_angles(fallen && (side || o.arms != ArmPosture::Wide) ? ArmPosture::Down : o.arms);
  for (double sy : {1.0, -1.0}) {
    b.blob({0, sy * 0.064, 0.515}, {0.024, 0.012, 0.032}, grey);  // ear
    // Leg: swung about the hip (walking: left and right opposite).
    const double a = sy * swing;
    const Eigen::Matrix3d lr = geometry::rot_y(a);
    const Eigen::Vector3d hip(0, sy * 0.05, 0.26);
    const Eigen::Vector3d knee = hip + lr * Eigen::Vector3d(0, 0, -0.10);
    const Eigen::Vector3d ankle = knee + lr * Eigen::Vector3d(0, 0, -0.103);
    b.limb(hip, knee, 0.045, white);
    b.part(Solid::Ellipsoid, knee, {0.046, 0.045, 0.03}, lr, grey);
    b.limb(knee, ankle, 0.041, white);
    if (fallen)
      b.part(Solid::Box, ankle + Eigen::Vector3d(0, 0, -0.03), {0.035, 0.045, 0.05}, lr, white);
    else
      b.part(Solid::Box, ankle + lr * Eigen::Vector3d(0.02, 0, -0.035), {0.08, 0.045, 0.022}, lr, white);
    // Arm: the posture's shoulder angles, swung against the leg of its side while walking.
    const double pitch = arm_pitch - 0.6 * a, roll = arm_roll;
    const Eigen::Vector3d dir(std::cos(pitch) * std::cos(roll), sy * std::sin(roll), -std::sin(pitch) * std::cos(roll));
    const Eigen::Vector3d shoulder(0, sy * 0.1, 0.43), elbow = shoulder + 0.105 * dir, hand = elbow + 0.09 * dir;
    b.blob(shoulder, {0.045, 0.04, 0.04}, white);
    b.limb(shoulder, elbow, 0.034, white);
    b.limb(elbow, hand, 0.03, white);
    b.limb(hand, hand + 0.04 * dir, 0.022, grey);
  }
  double lowest = 0;
  if (fallen) {
    lowest = 1e9;
    for (size_t i = first; i < out.size(); ++i) lowest = std::min(lowest, solid_bottom(out[i]));
  }
  for (size_t i = first; i < out.size(); ++i) {
    out[i].centre.z() -= lowest;  // a fallen body lies on the floor
    if (i >= casters) {
      out[i].casters = static_cast<int32_t>(first);
      out[i].n_casters = static_cast<uint8_t>(casters - first);
    }
  }
}

void World::add_person(const Person& p, std::vector<Solid>& out) const
{
  // A standing person of ellipsoids, scaled by height: legs, body, arms, head, hair. People stand
  // still (their shadows are baked into the renderer's ground once).
  const double h = p.height_m;
  const BodyPlacer b{geometry::rot_z(p.pose.theta), Eigen::Vector3d(p.pose.x, p.pose.y, 0), -1, out};
  for (double sy : {1.0, -1.0}) {
    b.limb({0, sy * 0.09, 0.52 * h}, {0.02, sy * 0.1, 0.04}, 0.075, p.trousers);
    b.limb({0, sy * 0.22, 0.8 * h}, {0.05, sy * 0.25, 0.47 * h}, 0.05, p.shirt);
    b.blob({0.05, sy * 0.25, 0.44 * h}, {0.04, 0.035, 0.05}, p.skin);
  }
  b.blob({0, 0, 0.68 * h}, {0.13, 0.2, 0.17 * h}, p.shirt);
  b.blob({0, 0, 0.925 * h}, {0.09, 0.08, 0.065 * h}, p.skin);
  b.blob({-0.015, 0, 0.955 * h}, {0.085, 0.082, 0.045 * h}, yuv_from_rgb(45, 35, 30));
}

void World::add_furniture(std::vector<Solid>& out) const
{
  // Team benches along the -y side line and the GameController desk: tables with a laptop, chairs.
  const double hw = own_.dims.carpet_half_width();
  const Yuv top = yuv_from_rgb(175, 165, 150), leg = yuv_from_rgb(70, 70, 75), laptop = yuv_from_rgb(40, 40, 45),
            chair = yuv_from_rgb(60, 70, 110);
  const size_t first = out.size();
  auto table = [&](double x, double y) {
    const Pose2 p{x, y, 0};
    add_box(out, p, 0, 0, 0.73, 0.8, 0.3, 0.02, top);
    for (double sx : {-0.75, 0.75})
      for (double sy : {-0.25, 0.25}) add_box(out, p, sx, sy, 0.355, 0.02, 0.02, 0.355, leg);
    add_box(out, p, 0.2, 0.05, 0.76, 0.17, 0.12, 0.01, laptop);
    add_box(out, p, 0.2, -0.06, 0.87, 0.17, 0.01, 0.11, laptop);
    for (double sx : {-0.4, 0.4}) {
      add_box(out, p, sx, -0.6, 0.45, 0.22, 0.22, 0.03, chair);
      add_box(out, p, sx, -0.8, 0.7, 0.22, 0.02, 0.22, chair);
      add_box(out, p, sx, -0.6, 0.21, 0.02, 0.02, 0.21, leg);
    }
  };
  for (double x : {-2.8, 0.0, 2.8})
    if (-hw - 1.1 > room_min_.y() + 1.0) table(x, -hw - 1.1);
  for (size_t i = first; i < out.size(); ++i) out[i].casts_shadow = true;
}

geometry::CameraMatrix World::camera_matrix(const WorldState& s, geometry::CameraId cam,
                                            const geometry::Intrinsics& intr) const
{
  return geometry::camera_matrix(cam, s.joints, s.torso_angle_x, s.torso_angle_y, intr);
}

Eigen::Isometry3d World::camera_to_world(const WorldState& s, const geometry::CameraMatrix& cm)
{
  Eigen::Isometry3d robot = Eigen::Isometry3d::Identity();
  robot.linear() = geometry::rot_z(s.robot.theta);
  robot.translation() = Eigen::Vector3d(s.robot.x, s.robot.y, 0);
  return robot * cm.camera_to_ground;
}

std::array<float, 2> World::sonar(const WorldState& s, uint64_t sample, const SonarConfig& cfg) const
{
  const auto e = sonar_echoes(s, sample, cfg);
  return {e[0].distance_m, e[1].distance_m};
}

std::array<SonarEcho, 2> World::sonar_echoes(const WorldState& s, uint64_t sample, const SonarConfig& cfg) const
{
  const SonarCone* cones[2] = {&cfg.left, &cfg.right};
  const uint64_t seed = scenario_.seed;
  auto chance = [&](uint64_t salt, int side) {
    return hash_uniform(seed ^ salt, sample * 2 + static_cast<uint64_t>(side));
  };
  const Eigen::Matrix3d torso = geometry::torso_rotation(s.torso_angle_x, s.torso_angle_y);
  const double torso_h = geometry::torso_height_m(s.joints, s.torso_angle_x, s.torso_angle_y);
  std::array<Eigen::Vector3d, kArmPoints> arms[2];
  arm_points(s.joints, true, arms[0]);
  arm_points(s.joints, false, arms[1]);

  // Robots and goal posts: 2-D cones in the ground plane, heard while the cone's axis is within
  // its vertical opening of the horizontal (a fallen robot's sonar looks at the floor or the sky).
  double object[2] = {-1, -1};
  for (int side = 0; side < 2; ++side) {
    const SonarCone& c = *cones[side];
    const Eigen::Vector3d axis =
        torso * Eigen::Vector3d(std::cos(c.heading_rad) * std::cos(cfg.tilt_rad),
                                std::sin(c.heading_rad) * std::cos(cfg.tilt_rad), -std::sin(cfg.tilt_rad));
    if (std::abs(std::asin(std::clamp(axis.z(), -1.0, 1.0))) > cfg.vertical_opening_rad / 2) continue;
    const Pose2 sensor = s.robot * Pose2{c.x_m, c.y_m, c.heading_rad};
    double best = -1;
    auto consider = [&](const Eigen::Vector2d& world, double r) {
      const double d = cone_distance(sensor.to_robot(world), r, c.opening_rad / 2);
      if (d >= 0 && (best < 0 || d < best)) best = d;
    };
    for (const ObstacleState& o : s.obstacles) consider({o.pose.x, o.pose.y}, kRobotRadius);
    for (const FieldPlacement& f : fields_) {
      const FieldDims& d = f.dims;
      for (double sx : {-1.0, 1.0})
        for (double sy : {-1.0, 1.0})
          consider(f.pose.to_field({sx * (d.length / 2 + d.goal_post_diameter / 2),
                                    sy * (d.goal_width / 2 + d.goal_post_diameter / 2)}),
                   d.goal_post_diameter / 2);
    }
    object[side] = best;
  }

  std::array<SonarEcho, 2> out{};
  for (int side = 0; side < 2; ++side) {
    const SonarCone& c = *cones[side];
    double first = -1;
    EchoSource source = EchoSource::None;
    auto echo = [&](double d, EchoSource from) {
      if (d >= 0 && (first < 0 || d < first)) first = d, source = from;
    };
    if (object[side] >= 0)
      echo(object[side] + cfg.noise_sigma_m * hash_gauss(seed ^ 0x50a0a0ULL, sample * 2 + static_cast<uint64_t>(side)),
           EchoSource::Obstacle);
    // Cross-talk: this receiver hears the other transmitter's echo off what the other cone
    // hears, over the path between the two transducer pairs.
    const int other = 1 - side;
    if (object[other] >= 0 && chance(0xc7055ULL, side) < cfg.crosstalk_probability) {
      const double baseline = std::hypot(cones[other]->x_m - c.x_m, cones[other]->y_m - c.y_m);
      echo(object[other] + baseline / 2 +
               cfg.noise_sigma_m * hash_gauss(seed ^ 0xc7056ULL, sample * 2 + static_cast<uint64_t>(side)),
           EchoSource::Crosstalk);
    }
    // The floor, where the direction edge_rad below the cone axis meets it (slant range: the
    // sonar measures time of flight).
    {
      const double dep = cfg.tilt_rad + cfg.floor.edge_rad;
      const Eigen::Vector3d e = torso * Eigen::Vector3d(std::cos(c.heading_rad) * std::cos(dep),
                                                        std::sin(c.heading_rad) * std::cos(dep), -std::sin(dep));
      const double h = std::max(0.02, torso_h + (torso * Eigen::Vector3d(c.x_m, c.y_m, cfg.z_m)).z());
      if (e.z() < -1e-3) {
        const double slant = h / -e.z();
        // Steeper incidence, stronger echo: the probability rises from its upright value to 1
        // at certain_rad below horizontal.
        const double upright = cfg.tilt_rad + cfg.floor.edge_rad, depression = std::asin(std::min(1.0, -e.z()));
        const double rise = cfg.floor.certain_rad > upright
                                ? std::clamp((depression - upright) / (cfg.floor.certain_rad - upright), 0.0, 1.0)
                                : 1.0;
        const double p = cfg.floor.probability + (1 - cfg.floor.probability) * rise;
        if (slant <= cfg.floor.max_range_m && chance(0xf100aULL, side) < p)
          echo(slant +
                   cfg.floor.noise_sigma_m * hash_gauss(seed ^ 0xf100bULL, sample * 2 + static_cast<uint64_t>(side)),
               EchoSource::Floor);
      }
    }
    // The own arms inside the cone (torso frame: the arms move with it).
    {
      const Eigen::Vector3d o(c.x_m, c.y_m, cfg.z_m);
      double nearest = -1;
      for (const auto& arm : arms) {
        for (const Eigen::Vector3d& p : arm) {
          const Eigen::Vector3d v = p - o;
          const double bearing = geometry::normalize_angle(std::atan2(v.y(), v.x()) - c.heading_rad);
          const double elevation = std::atan2(v.z(), std::hypot(v.x(), v.y())) + cfg.tilt_rad;
          if (v.x() <= 0 || std::abs(bearing) > c.opening_rad / 2 || std::abs(elevation) > cfg.vertical_opening_rad / 2)
            continue;
          if (nearest < 0 || v.norm() < nearest) nearest = v.norm();
        }
      }
      if (nearest >= 0 && chance(0xa4a5ULL, side) < cfg.arm_probability)
        echo(nearest + cfg.noise_sigma_m * hash_gauss(seed ^ 0xa4a6ULL, sample * 2 + static_cast<uint64_t>(side)),
             EchoSource::Arm);
    }
    double v = cfg.max_m;
    if (first >= 0 && first < cfg.max_m)
      v = std::clamp(first, cfg.min_m, cfg.max_m);
    else
      source = EchoSource::None;
    if (chance(0xd209ULL, side) < cfg.dropout_probability) v = cfg.max_m, source = EchoSource::Dropout;
    out[static_cast<size_t>(side)] = {static_cast<float>(v), source};
  }
  return out;
}

uint64_t hash64(uint64_t x)
{
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double hash_uniform(uint64_t seed, uint64_t index)
{
  return static_cast<double>(hash64(hash64(seed) ^ index) >> 11) * (1.0 / 9007199254740992.0);
}

double hash_gauss(uint64_t seed, uint64_t index)
{
  // Box-Muller from two hashed uniforms.
  const double u1 = std::max(hash_uniform(seed, index * 2), 1e-300);
  const double u2 = hash_uniform(seed, index * 2 + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}

const runtime::ParamTable<SonarConfig>& sonar_table()
{
  using runtime::in;
  constexpr double kDeg = 3.14159265358979323846 / 180;
  static const auto cone =
      runtime::ParamTable<SonarCone>()
          .number("x_m", &SonarCone::x_m, in(-0.3, 0.3), "m", "transducer pair, forward of the torso")
          .number("y_m", &SonarCone::y_m, in(-0.3, 0.3), "m", "transducer pair, to the left")
          .number("heading_deg", &SonarCone::heading_rad, in(-180, 180), "deg",
                  "cone axis, left positive (DESIGN §6: B-Human 2013, +-22.5 deg)", kDeg)
          .number("opening_deg", &SonarCone::opening_rad, runtime::Limits{0, 180, true, false}, "deg",
                  "full opening angle (DESIGN §6: 90 deg)", kDeg);
  static const auto floor =
      runtime::ParamTable<SonarFloor>()
          .number("probability", &SonarFloor::probability, in(0, 1), "",
                  "per measurement, when nothing nearer echoes, torso upright")
          .number("certain_deg", &SonarFloor::certain_rad, in(0, 90), "deg",
                  "from this depression below horizontal on (torso pitched, falling) the floor always echoes", kDeg)
          .number("edge_deg", &SonarFloor::edge_rad, in(0, 90), "deg",
                  "the floor echoes from this far below the cone axis", kDeg)
          .number("noise_sigma_m", &SonarFloor::noise_sigma_m, runtime::at_least(0), "m",
                  "range spread of floor echoes (standard deviation)")
          .number("max_range_m", &SonarFloor::max_range_m, runtime::above(0), "m",
                  "floor hits farther than this return nothing");
  static const auto t =
      runtime::ParamTable<SonarConfig>()
          .number("min_m", &SonarConfig::min_m, runtime::at_least(0), "m", "nearer echoes read as this")
          .number("max_m", &SonarConfig::max_m, runtime::above(0), "m", "no echo reads as this")
          .number("noise_sigma_m", &SonarConfig::noise_sigma_m, runtime::at_least(0), "m",
                  "measurement noise (standard deviation)")
          .number("z_m", &SonarConfig::z_m, in(-0.3, 0.3), "m",
                  "cone origins above the torso origin (Aldebaran: transducers at 50.9 and 69.8 mm)")
          .number("tilt_deg", &SonarConfig::tilt_rad, in(-90, 90), "deg",
                  "cone axes below the torso's x-y plane (Aldebaran: transducers tilted +15 and -10 deg)", kDeg)
          .number("vertical_opening_deg", &SonarConfig::vertical_opening_rad, runtime::Limits{0, 180, true, false},
                  "deg", "full vertical opening: what is heard above and below the axis (Aldebaran: 60 deg)", kDeg)
          .number("update_frames", &SonarConfig::update_frames, in(1, 100), "frames",
                  "one measurement every this many LoLA frames, LoLA repeats it in between")
          .number("dropout_probability", &SonarConfig::dropout_probability, in(0, 1), "",
                  "per measurement: no echo, the no-echo value max_m")
          .number("crosstalk_probability", &SonarConfig::crosstalk_probability, in(0, 1), "",
                  "per measurement: the receiver hears the other transmitter's echo")
          .number("arm_probability", &SonarConfig::arm_probability, in(0, 1), "",
                  "per measurement: an own arm inside the cone echoes")
          .nested("floor.", &SonarConfig::floor, floor)
          .nested("left.", &SonarConfig::left, cone)
          .nested("right.", &SonarConfig::right, cone)
          .rule("max_m", [](const SonarConfig& c) { return c.max_m > c.min_m ? "" : "must be greater than min_m"; });
  return t;
}

SonarConfig sim_sonar(const std::filesystem::path& config_dir)
{
  return sonar_table().read(runtime::Params::load(config_dir / "sim.yaml"), "sonar.");
}

}  // namespace naostack::sim
