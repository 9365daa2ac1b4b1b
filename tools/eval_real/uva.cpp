#include "tools/eval_real/uva.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

namespace naostack::eval_real {

namespace geo = naostack::geometry;

perceive::CameraPose read_uva_record(const std::filesystem::path& csv)
{
  const std::string name = csv.string();
  std::ifstream f(csv);
  if (!f) throw std::runtime_error(name + ": cannot open record");
  std::string header, row;
  if (!std::getline(f, header) || !std::getline(f, row))
    throw std::runtime_error(name + ": expected a header and one row");
  auto split = [](const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    std::string c;
    while (std::getline(ss, c, ',')) {
      while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
      v.push_back(c);
    }
    return v;
  };
  const auto keys = split(header), vals = split(row);
  if (keys.size() != vals.size())
    throw std::runtime_error(name + ": header has " + std::to_string(keys.size()) + " columns, row " +
                             std::to_string(vals.size()));
  auto get = [&](const std::string& k) {
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] != k) continue;
      char* end = nullptr;
      const double d = std::strtod(vals[i].c_str(), &end);
      if (end == vals[i].c_str() || *end || !std::isfinite(d))
        throw std::runtime_error(name + ": column '" + k + "' is not a number: '" + vals[i] + "'");
      return d;
    }
    throw std::runtime_error(name + ": no column '" + k + "'");
  };
  perceive::CameraPose p;
  p.head_yaw_rad = get("headyawsens");
  p.head_pitch_rad = get("headpitchsens");
  p.torso_angle_x_rad = get("anglex");
  p.torso_angle_y_rad = get("angley");
  return p;
}

std::map<std::string, UvaPlace> read_uva_positions(const std::filesystem::path& json)
{
  const std::string name = json.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(name);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(name + ": cannot open");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(name + ": not valid JSON: " + e.what());
  }
  const YAML::Node places = root["places"];
  if (!places || !places.IsMap()) throw std::runtime_error(name + ": no 'places' map");
  std::map<std::string, UvaPlace> out;
  for (const auto& kv : places) {
    const std::string k = kv.first.as<std::string>();
    UvaPlace p;
    try {
      p.x_m = kv.second["x_m"].as<double>();
      p.y_m = kv.second["y_m"].as<double>();
      p.heading_deg = kv.second["heading_deg"].as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(name + ": places." + k + ": needs numbers x_m, y_m, heading_deg");
    }
    out[k] = p;
  }
  return out;
}

FieldModel FieldModel::spl()
{
  // DESIGN.md §6: 9 x 6 m inside the lines, 0.7 m border, centre circle 1.5 m, penalty area
  // 1.65 x 4.0 m, goal area 0.6 x 2.2 m.
  FieldModel f;
  const double L = 4.5, W = 3.0;
  auto seg = [&](double x0, double y0, double x1, double y1) { f.lines.push_back({{x0, y0}, {x1, y1}}); };
  seg(-L, -W, L, -W);
  seg(-L, W, L, W);
  seg(-L, -W, -L, W);
  seg(L, -W, L, W);
  seg(0, -W, 0, W);
  for (const double s : {-1.0, 1.0}) {
    const double gx = s * L;
    seg(gx, -2.0, gx - s * 1.65, -2.0);
    seg(gx, 2.0, gx - s * 1.65, 2.0);
    seg(gx - s * 1.65, -2.0, gx - s * 1.65, 2.0);
    seg(gx, -1.1, gx - s * 0.6, -1.1);
    seg(gx, 1.1, gx - s * 0.6, 1.1);
    seg(gx - s * 0.6, -1.1, gx - s * 0.6, 1.1);
  }
  const int n = 48;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, b = 2 * M_PI * (i + 1) / n;
    seg(0.75 * std::cos(a), 0.75 * std::sin(a), 0.75 * std::cos(b), 0.75 * std::sin(b));
  }
  const double cl = L + 0.7, cw = W + 0.7;
  f.carpet_edge = {{{-cl, -cw}, {cl, -cw}}, {{cl, -cw}, {cl, cw}}, {{cl, cw}, {-cl, cw}}, {{-cl, cw}, {-cl, -cw}}};
  return f;
}

cv::Mat line_distance(const cv::Mat& bgr, const geo::CameraMatrix& cm)
{
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  // Top-hat: brighter than the 15x15 neighbourhood's opening (a 5 cm line is at most ~40 px wide
  // close to the feet; the lower camera's close lines are wider, the top-hat keeps their edges).
  cv::Mat tophat;
  cv::morphologyEx(gray, tophat, cv::MORPH_TOPHAT, cv::getStructuringElement(cv::MORPH_RECT, {31, 31}));
  cv::Mat white(bgr.size(), CV_8U, cv::Scalar(0));
  const auto h = geo::horizon_row(cm);
  const int first = h ? std::clamp(static_cast<int>(*h) + 4, 0, bgr.rows) : 0;
  for (int y = first; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const int mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
      if (tophat.at<uint8_t>(y, x) > 40 && mn > 120 && mx - mn < 60) white.at<uint8_t>(y, x) = 255;
    }
  cv::Mat inv = 255 - white, dist;
  cv::distanceTransform(inv, dist, cv::DIST_L2, 3);
  return dist;
}

double line_residual(const FieldModel& f, const geo::CameraMatrix& cm, const geo::Pose2& place, const cv::Mat& distance,
                     double truncate_px, int* samples, double max_range_m)
{
  double sum = 0;
  int n = 0;
  for (const auto& [a, b] : f.lines) {
    const double len = (b - a).norm();
    const int steps = std::max(1, static_cast<int>(len / 0.05));
    for (int i = 0; i <= steps; ++i) {
      const Eigen::Vector2d p = place.to_robot(a + (b - a) * (double(i) / steps));
      if (p.x() <= 0.05 || p.norm() > max_range_m) continue;
      const auto px = geo::field_to_image(cm, p);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() >= distance.cols || px->y() >= distance.rows) continue;
      sum += std::min<double>(truncate_px, distance.at<float>(static_cast<int>(px->y()), static_cast<int>(px->x())));
      ++n;
    }
  }
  if (samples) *samples = n;
  return n >= 20 ? sum / n : truncate_px;
}

PlaceFit fit_place(const FieldModel& f, const geo::CameraMatrix& cm, const cv::Mat& distance, const geo::Pose2& start,
                   double radius_m, double heading_rad, double truncate_px)
{
  PlaceFit best{start, line_residual(f, cm, start, distance, truncate_px, nullptr), 0};
  // Coarse grid, then a pattern search with halving steps.
  const double dxy = 0.1, dth = 2.0 * M_PI / 180;
  for (double dx = -radius_m; dx <= radius_m + 1e-9; dx += dxy)
    for (double dy = -radius_m; dy <= radius_m + 1e-9; dy += dxy)
      for (double dt = -heading_rad; dt <= heading_rad + 1e-9; dt += dth) {
        const geo::Pose2 p{start.x + dx, start.y + dy, start.theta + dt};
        const double r = line_residual(f, cm, p, distance, truncate_px, nullptr);
        if (r < best.residual_px) best = {p, r, 0};
      }
  double sx = dxy / 2, st = dth / 2;
  while (sx > 0.002) {
    bool moved = false;
    for (const auto& d : {Eigen::Vector3d(sx, 0, 0), Eigen::Vector3d(-sx, 0, 0), Eigen::Vector3d(0, sx, 0),
                          Eigen::Vector3d(0, -sx, 0), Eigen::Vector3d(0, 0, st), Eigen::Vector3d(0, 0, -st)}) {
      const geo::Pose2 p{best.place.x + d.x(), best.place.y + d.y(), best.place.theta + d.z()};
      const double r = line_residual(f, cm, p, distance, truncate_px, nullptr);
      if (r < best.residual_px - 1e-9) {
        best = {p, r, 0};
        moved = true;
      }
    }
    if (!moved) {
      sx /= 2;
      st /= 2;
    }
  }
  best.place.theta = geo::normalize_angle(best.place.theta);
  best.residual_px = line_residual(f, cm, best.place, distance, truncate_px, &best.samples);
  return best;
}

std::vector<float> carpet_edge_rows(const geo::CameraMatrix& cm, const geo::Pose2& place, int width, int height,
                                    double half_length_m, double half_width_m)
{
  std::vector<float> out(static_cast<size_t>(width), -1.f);
  auto on_carpet = [&](double u, double v) {
    const auto g = geo::image_to_field(cm, {u, v});
    if (!g) return false;
    const Eigen::Vector2d f = place.to_field(*g);
    return std::abs(f.x()) <= half_length_m && std::abs(f.y()) <= half_width_m;
  };
  for (int x = 0; x < width; ++x) {
    const double u = x + 0.5;
    if (!on_carpet(u, height - 0.5)) continue;
    int y = height - 1;
    while (y > 0 && on_carpet(u, y - 0.5)) --y;
    out[static_cast<size_t>(x)] = static_cast<float>(y);
  }
  return out;
}

}  // namespace naostack::eval_real
