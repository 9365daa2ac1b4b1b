#include "services/visual_obstacles/node.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>

#include "services/common/color/green_classifier.hpp"

namespace naostack::visual_obstacles {

const runtime::ParamTable<NodeParams>& node_table()
{
  static const auto t =
      runtime::ParamTable<NodeParams>()
          .nested("", &NodeParams::detector, params_table())
          .nested("green.", &NodeParams::green, color::green_box_table())
          .number("boundary.wait_ms", &NodeParams::wait_ms, runtime::at_least(0), "ms",
                  "an image waits this long for its nao/field_boundary before it is processed without it");
  return t;
}

VisualObstaclesNode::VisualObstaclesNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(node_table())), detector_(p_.detector, color::GreenClassifier(p_.green)),
      classifiers_(color::GreenClassifier(p_.green)), wait_ns_(static_cast<uint64_t>(p_.wait_ms) * 1'000'000ull),
      pub_(publish(topics::visual_obstacles))
{
  out_->obstacles().reserve(Detector::max_obstacles);
  boundary_rows_.reserve(1280);
  hull_.reserve(nao::MAX_BOUNDARY_POINTS);
  for (auto& s : slots_) {
    s.boundary->hull_image().reserve(nao::MAX_BOUNDARY_POINTS);
    s.boundary->spots_image().reserve(nao::MAX_BOUNDARY_POINTS);
    s.boundary->hull_field_m().reserve(nao::MAX_BOUNDARY_POINTS);
  }
  subscribe(topics::camera_upper, [this](const nao::CameraImage& m) { on_image(0, m); });
  subscribe(topics::camera_lower, [this](const nao::CameraImage& m) { on_image(1, m); });
  subscribe(topics::field_boundary, [this](const nao::FieldBoundary& b) { on_boundary(b); });
  subscribe(topics::odometry, [this](const nao::Odometry& o) { on_odometry(o); });
  subscribe(topics::field_color, [this](const nao::FieldColor& m) {
    if (m.camera() <= 1) classifiers_.update(m.camera(), color::from_msg(m), m.confident());
  });
  every(
      std::chrono::milliseconds(5), [this] { tick(); }, "an image goes without boundary after boundary.wait_ms");
}

void VisualObstaclesNode::reject(std::string_view key, const std::function<std::string()>& what)
{
  ++rejected_;
  diag(runtime::Severity::warning, key, what);
}

void VisualObstaclesNode::on_image(int camera, const nao::CameraImage& m)
{
  const char* topic = camera == 0 ? topics::camera_upper : topics::camera_lower;
  const size_t bytes = static_cast<size_t>(m.width()) * m.height() * 2;
  if (m.width() == 0 || m.height() == 0 || (m.width() % 2) != 0 || bytes > m.data().size()) {
    reject("image", [&] {
      return std::string(topic) + ": image " + std::to_string(m.width()) + "x" + std::to_string(m.height()) +
             " does not fit the " + std::to_string(m.data().size()) + "-byte YUYV payload; skipped";
    });
    return;
  }
  Slot& s = slots_[static_cast<size_t>(camera)];
  // An older image still waiting for its boundary goes now, without it.
  if (s.pending) process(s, camera, nullptr);
  *s.image = m;
  s.pending = true;
  s.received_ns = runtime::now_ns();
  if (s.boundary_fresh && s.boundary->image_stamp_ns() == m.header().stamp_ns()) process(s, camera, s.boundary.get());
}

void VisualObstaclesNode::on_boundary(const nao::FieldBoundary& b)
{
  if (b.camera() > 1) {
    reject("boundary", [&] {
      return std::string(topics::field_boundary.name) + ": camera " + std::to_string(b.camera()) +
             " is neither 0 (upper) nor 1 (lower)";
    });
    return;
  }
  Slot& s = slots_[b.camera()];
  if (s.pending && s.image->header().stamp_ns() == b.image_stamp_ns()) {
    process(s, b.camera(), &b);
    return;
  }
  *s.boundary = b;  // may belong to an image not here yet
  s.boundary_fresh = true;
}

void VisualObstaclesNode::on_odometry(const nao::Odometry& o)
{
  odo_[odo_next_] = {o.header().stamp_ns(), {o.pose().x_m(), o.pose().y_m(), o.pose().theta_rad()}};
  odo_next_ = (odo_next_ + 1) % odo_.size();
  odo_count_ = std::min(odo_count_ + 1, odo_.size());
}

geometry::Pose2 VisualObstaclesNode::odometry_at(uint64_t stamp_ns) const
{
  // Nearest odometry sample in time (83 Hz: within 6 ms of the image).
  geometry::Pose2 best;
  uint64_t best_dt = UINT64_MAX;
  for (size_t i = 0; i < odo_count_; ++i) {
    const auto& s = odo_[i];
    const uint64_t dt = s.stamp_ns > stamp_ns ? s.stamp_ns - stamp_ns : stamp_ns - s.stamp_ns;
    if (dt < best_dt) {
      best_dt = dt;
      best = s.pose;
    }
  }
  return best;
}

void VisualObstaclesNode::tick()
{
  const uint64_t now = runtime::now_ns();
  for (int c = 0; c < 2; ++c) {
    Slot& s = slots_[static_cast<size_t>(c)];
    if (s.pending && now - s.received_ns >= wait_ns_) process(s, c, nullptr);
  }
}

void VisualObstaclesNode::process(Slot& s, int camera, const nao::FieldBoundary* boundary)
{
  s.pending = false;
  s.boundary_fresh = false;
  const nao::CameraImage& img = *s.image;
  const geometry::CameraMatrix cm = geometry::from_msg(img.camera_matrix(), img.width(), img.height());
  std::span<const float> rows;
  if (boundary && boundary->valid() && !boundary->hull_image().empty()) {
    hull_.clear();
    for (const auto& p : boundary->hull_image()) hull_.emplace_back(p.x(), p.y());
    boundary_rows_from_hull(hull_, img.width(), boundary_rows_);
    rows = boundary_rows_;
  } else if (boundary) {
    // The image has no field (field_boundary found none): nothing stands on it. The boundary at
    // the image's bottom leaves no row to scan.
    ++without_field_;
    boundary_rows_.assign(img.width(), static_cast<float>(img.height()));
    rows = boundary_rows_;
  } else {
    ++without_boundary_;
  }
  try {
    const color::YuyvView view(img.data().data(), img.width(), img.height());
    detector_.set_classifier(classifiers_.classifier(camera));
    const Result& r =
        detector_.process(view, cm, camera, rows, odometry_at(img.header().stamp_ns()), img.header().stamp_ns());
    nao::VisualObstacles& out = *out_;
    out.header().stamp_ns(img.header().stamp_ns());
    out.image_stamp_ns(img.header().stamp_ns());
    out.camera(static_cast<uint8_t>(camera));
    out.obstacles().clear();
    for (const Obstacle& o : r.obstacles) {
      nao::VisualObstacle v;
      v.foot_image().x(static_cast<float>(o.foot_image.x()));
      v.foot_image().y(static_cast<float>(o.foot_image.y()));
      v.foot_field_m().x(static_cast<float>(o.foot_field.x()));
      v.foot_field_m().y(static_cast<float>(o.foot_field.y()));
      v.width_m(static_cast<float>(o.width_m));
      v.height_m(static_cast<float>(o.height_m));
      v.camera(static_cast<uint8_t>(o.camera));
      v.stitched(o.stitched);
      out.obstacles().push_back(v);
    }
    pub_.publish(out);
    ++processed_;
  } catch (const std::exception& e) {
    reject("process",
           [&] { return std::string(camera == 0 ? topics::camera_upper : topics::camera_lower) + ": " + e.what(); });
  }
}

}  // namespace naostack::visual_obstacles
