#include "services/field_boundary/node.hpp"

#include <algorithm>

namespace naostack::field_boundary {

namespace {

template <class Seq> void copy_points(const std::vector<Point>& from, Seq& to)
{
  to.clear();
  const size_t n = std::min<size_t>(from.size(), nao::MAX_BOUNDARY_POINTS);
  for (size_t i = 0; i < n; ++i) {
    nao::Point2 p;
    p.x(from[i].x());
    p.y(from[i].y());
    to.push_back(p);
  }
}

}  // namespace

const runtime::ParamTable<NodeParams>& node_table()
{
  static const auto t = runtime::ParamTable<NodeParams>()
                            .nested("", &NodeParams::detector, params_table())
                            .nested("green.", &NodeParams::green, color::green_box_table());
  return t;
}

void to_msg(const Boundary& b, nao::FieldBoundary& m)
{
  m.camera(static_cast<uint8_t>(b.camera));
  m.valid(b.valid);
  copy_points(b.spots, m.spots_image());
  copy_points(b.hull, m.hull_image());
  copy_points(b.hull_field_m, m.hull_field_m());
}

FieldBoundaryNode::FieldBoundaryNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(node_table())), detector_(p_.detector, color::GreenClassifier(p_.green)),
      classifiers_(color::GreenClassifier(p_.green)), pub_(publish(topics::field_boundary))
{
  msg_.spots_image().reserve(nao::MAX_BOUNDARY_POINTS);
  msg_.hull_image().reserve(nao::MAX_BOUNDARY_POINTS);
  msg_.hull_field_m().reserve(nao::MAX_BOUNDARY_POINTS);
  subscribe(topics::odometry, [this](const nao::Odometry& o) { on_odometry(o); });
  subscribe(topics::camera_upper, [this](const nao::CameraImage& i) { on_image(i); });
  subscribe(topics::camera_lower, [this](const nao::CameraImage& i) { on_image(i); });
  subscribe(topics::field_color, [this](const nao::FieldColor& m) {
    if (m.camera() <= 1) classifiers_.update(m.camera(), color::from_msg(m), m.confident());
  });
}

FieldBoundaryNode::~FieldBoundaryNode()
{
  shutdown();
}

void FieldBoundaryNode::on_odometry(const nao::Odometry& o)
{
  auto& s = odo_[odo_next_];
  s.stamp_ns = o.header().stamp_ns();
  s.pose = geometry::Pose2{o.pose().x_m(), o.pose().y_m(), o.pose().theta_rad()};
  odo_next_ = (odo_next_ + 1) % odo_.size();
  odo_count_ = std::min(odo_count_ + 1, odo_.size());
}

geometry::Pose2 FieldBoundaryNode::odometry_at(uint64_t stamp_ns) const
{
  // Nearest sample in time; without odometry the robot is assumed still.
  const OdoSample* best = nullptr;
  uint64_t best_d = UINT64_MAX;
  for (size_t i = 0; i < odo_count_; ++i) {
    const auto& s = odo_[i];
    const uint64_t d = s.stamp_ns > stamp_ns ? s.stamp_ns - stamp_ns : stamp_ns - s.stamp_ns;
    if (d < best_d) {
      best_d = d;
      best = &s;
    }
  }
  return best ? best->pose : geometry::Pose2{};
}

void FieldBoundaryNode::report_bad_image(const nao::CameraImage& img, const std::string& what)
{
  // At most a line a second (diag's limit per key), so a broken camera cannot flood the log; the
  // node keeps running and publishes an invalid boundary for it.
  ++bad_images_;
  diag(runtime::Severity::warning, "bad_image", [&] {
    return "camera " + std::to_string(img.camera()) + " image seq " + std::to_string(img.header().seq()) + ": " + what +
           " (" + std::to_string(bad_images_) + " bad images so far)";
  });
}

void FieldBoundaryNode::on_image(const nao::CameraImage& img)
{
  ++images_;
  msg_.header().stamp_ns(runtime::now_ns());
  msg_.image_stamp_ns(img.header().stamp_ns());
  const uint32_t width = img.width();
  const uint32_t height = img.height();
  const bool size_ok = width > 0 && height > 0 && (width % 2) == 0 && uint64_t{width} * height * 2 <= img.data().size();
  const bool cam_ok = img.camera() <= 1;
  if (!size_ok || !cam_ok || !img.camera_matrix().valid()) {
    report_bad_image(img, !size_ok  ? "bad size " + std::to_string(width) + "x" + std::to_string(height)
                          : !cam_ok ? "unknown camera id " + std::to_string(img.camera())
                                    : "invalid camera matrix");
    Boundary none;
    none.camera = cam_ok ? static_cast<geometry::CameraId>(img.camera()) : geometry::CameraId::Upper;
    to_msg(none, msg_);
    // The image's id as it came (an octet here: an id over 255 is said as 255).
    msg_.camera(static_cast<uint8_t>(std::min<uint32_t>(img.camera(), 255)));
    pub_.publish(msg_);
    return;
  }
  // Both fit the data array, so an int each.
  const int w = static_cast<int>(width);
  const int h = static_cast<int>(height);

  const auto camera = static_cast<geometry::CameraId>(img.camera());
  detector_.set_classifier(classifiers_.classifier(img.camera()));
  const color::YuyvView view(img.data().data(), w, h);
  const geometry::CameraMatrix cm = geometry::from_msg(img.camera_matrix(), w, h);
  const uint64_t stamp = img.header().stamp_ns();
  const geometry::Pose2 odo = odometry_at(stamp);
  const std::vector<Point>* carried = nullptr;
  if (camera == geometry::CameraId::Upper)
    carried = &lower_memory_.carried(odo, stamp, detector_.params().carry_max_age_s);
  const Boundary& b = detector_.detect(view, cm, camera, carried);
  if (camera == geometry::CameraId::Lower) {
    if (b.valid)
      lower_memory_.remember(b.hull_field_m, odo, stamp);
    else
      lower_memory_.clear();
  }
  to_msg(b, msg_);
  pub_.publish(msg_);
}

}  // namespace naostack::field_boundary
