#include "monitor/foxglove/messages.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "monitor/format.hpp"

namespace naostack::foxglove {

using nlohmann::json;

namespace {

// Pieces of the JSON schemas: only the fields this file sends, typed as Foxglove's schemas type them.
json num()
{
  return {{"type", "number"}};
}
json integer()
{
  return {{"type", "integer"}};
}
json str()
{
  return {{"type", "string"}};
}
json obj(json props)
{
  return {{"type", "object"}, {"properties", std::move(props)}};
}
json arr(json items)
{
  return {{"type", "array"}, {"items", std::move(items)}};
}
json time_schema()
{
  return obj({{"sec", integer()}, {"nsec", integer()}});
}
json vec2_schema()
{
  return obj({{"x", num()}, {"y", num()}});
}
json vec3_schema()
{
  return obj({{"x", num()}, {"y", num()}, {"z", num()}});
}
json color_schema()
{
  return obj({{"r", num()}, {"g", num()}, {"b", num()}, {"a", num()}});
}
json pose_schema()
{
  return obj(
      {{"position", vec3_schema()}, {"orientation", obj({{"x", num()}, {"y", num()}, {"z", num()}, {"w", num()}})}});
}

json make_schema(const std::string& title, json props)
{
  json s = obj(std::move(props));
  s["title"] = title;
  return s;
}

std::map<std::string, std::string> make_schemas()
{
  std::map<std::string, std::string> out;
  out[kRawImage] = make_schema(kRawImage, {{"timestamp", time_schema()},
                                           {"frame_id", str()},
                                           {"width", integer()},
                                           {"height", integer()},
                                           {"encoding", str()},
                                           {"step", integer()},
                                           {"data", {{"type", "string"}, {"contentEncoding", "base64"}}}})
                       .dump();
  const json circle = obj({{"timestamp", time_schema()},
                           {"position", vec2_schema()},
                           {"diameter", num()},
                           {"thickness", num()},
                           {"fill_color", color_schema()},
                           {"outline_color", color_schema()}});
  const json points = obj({{"timestamp", time_schema()},
                           {"type", integer()},
                           {"points", arr(vec2_schema())},
                           {"outline_color", color_schema()},
                           {"outline_colors", arr(color_schema())},
                           {"fill_color", color_schema()},
                           {"thickness", num()}});
  const json text = obj({{"timestamp", time_schema()},
                         {"position", vec2_schema()},
                         {"text", str()},
                         {"font_size", num()},
                         {"text_color", color_schema()},
                         {"background_color", color_schema()}});
  out[kImageAnnotations] =
      make_schema(kImageAnnotations, {{"circles", arr(circle)}, {"points", arr(points)}, {"texts", arr(text)}}).dump();
  const json cube = obj({{"pose", pose_schema()}, {"size", vec3_schema()}, {"color", color_schema()}});
  const json cylinder = obj({{"pose", pose_schema()},
                             {"size", vec3_schema()},
                             {"bottom_scale", num()},
                             {"top_scale", num()},
                             {"color", color_schema()}});
  const json arrow = obj({{"pose", pose_schema()},
                          {"shaft_length", num()},
                          {"shaft_diameter", num()},
                          {"head_length", num()},
                          {"head_diameter", num()},
                          {"color", color_schema()}});
  const json entity = obj({{"timestamp", time_schema()},
                           {"frame_id", str()},
                           {"id", str()},
                           {"lifetime", obj({{"sec", integer()}, {"nsec", integer()}})},
                           {"frame_locked", {{"type", "boolean"}}},
                           {"cubes", arr(cube)},
                           {"spheres", arr(cube)},
                           {"cylinders", arr(cylinder)},
                           {"arrows", arr(arrow)},
                           // Sent empty (Foxglove's schema requires them).
                           {"metadata", arr(obj({{"key", str()}, {"value", str()}}))},
                           {"lines", arr(obj({}))},
                           {"triangles", arr(obj({}))},
                           {"texts", arr(obj({}))},
                           {"models", arr(obj({}))}});
  out[kSceneUpdate] =
      make_schema(kSceneUpdate,
                  {{"deletions", arr(obj({{"timestamp", time_schema()}, {"type", integer()}, {"id", str()}}))},
                   {"entities", arr(entity)}})
          .dump();
  return out;
}

json stamp(uint64_t ns)
{
  return {{"sec", static_cast<uint32_t>(ns / 1000000000ull)}, {"nsec", static_cast<uint32_t>(ns % 1000000000ull)}};
}
json color(double r, double g, double b, double a = 1)
{
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
json point(double x, double y)
{
  return {{"x", x}, {"y", y}};
}
// A pose in the plane: position (x, y, z) and a rotation by yaw about z.
json pose(double x, double y, double z, double yaw = 0)
{
  return {{"position", {{"x", x}, {"y", y}, {"z", z}}},
          {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}}}};
}
json size3(double x, double y, double z)
{
  return {{"x", x}, {"y", y}, {"z", z}};
}
double finite(double v)
{
  return std::isfinite(v) ? v : 0.0;
}

json entity(const std::string& frame, const std::string& id, uint64_t ns)
{
  return {{"timestamp", stamp(ns)},
          {"frame_id", frame},
          {"id", id},
          {"lifetime", {{"sec", 1}, {"nsec", 0}}},  // a robot that stops sending vanishes
          {"frame_locked", false},
          {"cubes", json::array()},
          {"spheres", json::array()},
          {"cylinders", json::array()},
          {"arrows", json::array()},
          {"metadata", json::array()},
          {"lines", json::array()},
          {"triangles", json::array()},
          {"texts", json::array()},
          {"models", json::array()}};
}

json robot_cube(double x, double y, double theta)
{
  // A NAO standing: about 0.3 x 0.3 m, 0.58 m high.
  return {{"pose", pose(x, y, 0.29, theta)}, {"size", size3(0.3, 0.3, 0.58)}, {"color", color(0.2, 0.4, 1.0, 0.8)}};
}
json obstacle_cylinder(double x, double y, double diameter)
{
  return {{"pose", pose(x, y, 0.3)},
          {"size", size3(diameter, diameter, 0.6)},
          {"bottom_scale", 1.0},
          {"top_scale", 1.0},
          {"color", color(1.0, 0.3, 0.1, 0.8)}};
}

// The image's JSON with its pixels as base64 spliced in last: base64 needs no escaping, and a
// camera image's 819,200 characters are then copied once instead of scanned and copied again.
std::string image(const std::string& frame, uint64_t ns, uint32_t w, uint32_t h, const char* encoding, uint32_t step,
                  const uint8_t* data, size_t n)
{
  std::string out = json{{"timestamp", stamp(ns)}, {"frame_id", frame}, {"width", w}, {"height", h},
                         {"encoding", encoding},   {"step", step}}
                        .dump();
  out.pop_back();  // the closing brace
  out += ",\"data\":\"";
  out += monitor::base64(data, n);
  out += "\"}";
  return out;
}

}  // namespace

const std::string& json_schema(const std::string& schema_name)
{
  static const auto schemas = make_schemas();
  const auto it = schemas.find(schema_name);
  if (it == schemas.end()) throw std::invalid_argument("no JSON schema for '" + schema_name + "'");
  return it->second;
}

std::string camera_frame(const std::string& robot, unsigned camera)
{
  return robot + (camera == 0 ? "/camera/upper" : "/camera/lower");
}

std::string thumbnail_image(const nao::Thumbnail& t, const std::string& robot)
{
  const uint32_t w = t.width(), h = t.height();
  const size_t n = std::min(static_cast<size_t>(w) * h, t.pixels().size());
  std::vector<uint8_t> rgb(n * 6);
  for (size_t i = 0; i < n; ++i) {
    monitor::thumbnail_rgb(t.pixels()[i], &rgb[i * 6]);
    std::copy_n(&rgb[i * 6], 3, &rgb[i * 6 + 3]);
  }
  const uint32_t rows = w ? static_cast<uint32_t>(n / w) : 0;
  return image(camera_frame(robot, t.camera()), t.header().stamp_ns(), 2 * w, rows, "rgb8", 6 * w, rgb.data(),
               rgb.size());
}

std::string camera_image(const nao::CameraImage& i, const std::string& robot)
{
  const size_t n = std::min(static_cast<size_t>(i.width()) * i.height() * 2, i.data().size());
  const uint32_t rows = i.width() ? static_cast<uint32_t>(n / (2 * i.width())) : 0;
  return image(camera_frame(robot, i.camera()), i.header().stamp_ns(), i.width(), rows, "yuyv", 2 * i.width(),
               i.data().data(), n);
}

std::string image_annotations(const nao::FieldBoundary* boundary, const nao::VisualObstacles* obstacles, double sx,
                              double sy, uint64_t ns)
{
  json circles = json::array(), points = json::array(), texts = json::array();
  if (boundary && boundary->valid()) {
    json hull = json::array(), spots = json::array();
    for (const auto& p : boundary->hull_image()) hull.push_back(point(finite(p.x()) * sx, finite(p.y()) * sy));
    for (const auto& p : boundary->spots_image()) spots.push_back(point(finite(p.x()) * sx, finite(p.y()) * sy));
    points.push_back({{"timestamp", stamp(ns)},
                      {"type", 3},  // LINE_STRIP
                      {"points", hull},
                      {"outline_color", color(1, 1, 0)},
                      {"outline_colors", json::array()},
                      {"fill_color", color(0, 0, 0, 0)},
                      {"thickness", 2.0}});
    points.push_back({{"timestamp", stamp(ns)},
                      {"type", 1},  // POINTS
                      {"points", spots},
                      {"outline_color", color(0, 1, 1)},
                      {"outline_colors", json::array()},
                      {"fill_color", color(0, 1, 1)},
                      {"thickness", 3.0}});
  }
  if (obstacles) {
    for (const auto& o : obstacles->obstacles()) {
      const double x = finite(o.foot_image().x()) * sx, y = finite(o.foot_image().y()) * sy;
      circles.push_back({{"timestamp", stamp(ns)},
                         {"position", point(x, y)},
                         {"diameter", std::max(4.0, 40 * sx)},
                         {"thickness", 2.0},
                         {"fill_color", color(1, 0, 0, 0.3)},
                         {"outline_color", color(1, 0, 0)}});
      char label[64];
      std::snprintf(label, sizeof label, "%.2f x %.2f m", finite(o.width_m()), finite(o.height_m()));
      texts.push_back({{"timestamp", stamp(ns)},
                       {"position", point(x, y)},
                       {"text", label},
                       {"font_size", std::max(6.0, 14 * sx)},
                       {"text_color", color(1, 1, 1)},
                       {"background_color", color(0, 0, 0, 0.5)}});
    }
  }
  return json{{"circles", circles}, {"points", points}, {"texts", texts}}.dump();
}

std::string obstacle_scene(const nao::ObstacleModel& m, const std::string& robot)
{
  const uint64_t ns = m.header().stamp_ns();
  json e = entity(robot, robot + "/obstacle_model", ns);
  e["cubes"].push_back(robot_cube(0, 0, 0));
  for (const auto& o : m.obstacles()) {
    const double sd = std::sqrt(std::max(0.0, finite(std::max(o.covariance().xx(), o.covariance().yy()))));
    e["cylinders"].push_back(
        obstacle_cylinder(finite(o.position_m().x()), finite(o.position_m().y()), std::max(0.2, 2 * sd)));
  }
  return json{{"deletions", json::array()}, {"entities", json::array({e})}}.dump();
}

std::string ground_truth_scene(const nao::GroundTruth& g, const std::string& robot)
{
  const uint64_t ns = g.header().stamp_ns();
  json e = entity("field", robot + "/ground_truth", ns);
  const auto& p = g.robot_pose_field();
  const double x = finite(p.x_m()), y = finite(p.y_m()), th = finite(p.theta_rad());
  e["cubes"].push_back(robot_cube(x, y, th));
  e["arrows"].push_back({{"pose", pose(x, y, 0.6, th)},
                         {"shaft_length", 0.3},
                         {"shaft_diameter", 0.04},
                         {"head_length", 0.1},
                         {"head_diameter", 0.08},
                         {"color", color(1, 1, 1)}});
  e["spheres"].push_back({{"pose", pose(finite(g.ball_field_m().x()), finite(g.ball_field_m().y()), 0.05)},
                          {"size", size3(0.1, 0.1, 0.1)},
                          {"color", color(1, 1, 1)}});
  for (const auto& o : g.obstacles())
    e["cylinders"].push_back(
        obstacle_cylinder(finite(o.position_field_m().x()), finite(o.position_field_m().y()), 0.4));
  return json{{"deletions", json::array()}, {"entities", json::array({e})}}.dump();
}

}  // namespace naostack::foxglove
