#include "services/field_color/node.hpp"

#include <algorithm>
#include <cmath>

namespace naostack::field_color {

const runtime::ParamTable<NodeParams>& node_table()
{
  using runtime::above;
  static const auto t = runtime::ParamTable<NodeParams>()
                            .nested("", &NodeParams::model, color::field_color_table())
                            .number("update_period_s", &NodeParams::update_period_s, above(0), "s",
                                    "at most one estimate per camera per period")
                            .number("boundary_max_age_s", &NodeParams::boundary_max_age_s, above(0), "s",
                                    "the region is below the camera's last valid boundary when it is younger than this")
                            .number("boundary_window_s", &NodeParams::boundary_window_s, above(0), "s",
                                    "share of the camera's images with a valid boundary, over this window");
  return t;
}

FieldColorNode::FieldColorNode(runtime::NodeContext& ctx)
    : Node(ctx), p_(declare(node_table())), cams_{Camera(p_.model, p_.boundary_max_age_s),
                                                  Camera(p_.model, p_.boundary_max_age_s)},
      pub_(publish(topics::field_color))
{
  subscribe(topics::camera_upper, [this](const nao::CameraImage& i) { on_image(i); });
  subscribe(topics::camera_lower, [this](const nao::CameraImage& i) { on_image(i); });
  subscribe(topics::field_boundary, [this](const nao::FieldBoundary& b) { on_boundary(b); });
}

FieldColorNode::~FieldColorNode()
{
  shutdown();
}

void FieldColorNode::on_boundary(const nao::FieldBoundary& b)
{
  if (b.camera() > 1) return;
  Camera& c = cams_[b.camera()];
  const uint64_t stamp = b.image_stamp_ns();
  c.boundaries.emplace_back(stamp, b.valid());
  if (b.valid()) ++c.valid_in_window;
  const auto window_ns = static_cast<uint64_t>(p_.boundary_window_s * 1e9);
  while (!c.boundaries.empty() && c.boundaries.front().first + window_ns < stamp) {
    if (c.boundaries.front().second) --c.valid_in_window;
    c.boundaries.pop_front();
  }
  if (b.valid() && b.hull_image().size() >= 2) {
    hull_.clear();
    for (const auto& q : b.hull_image()) hull_.emplace_back(q.x(), q.y());
    c.tracker.on_boundary(hull_, true, stamp);
  }
}

void FieldColorNode::on_image(const nao::CameraImage& img)
{
  const uint32_t width = img.width(), height = img.height();
  const bool size_ok = width > 0 && height > 0 && (width % 2) == 0 && uint64_t{width} * height * 2 <= img.data().size();
  if (!size_ok || img.camera() > 1 || !img.camera_matrix().valid()) {
    ++bad_images_;
    diag(runtime::Severity::warning, "bad_image", [&] {
      return "camera " + std::to_string(img.camera()) + " image seq " + std::to_string(img.header().seq()) +
             (!size_ok           ? ": bad size " + std::to_string(width) + "x" + std::to_string(height)
              : img.camera() > 1 ? ": unknown camera id"
                                 : ": invalid camera matrix") +
             " (" + std::to_string(bad_images_) + " bad images so far)";
    });
    return;
  }
  const int cam = img.camera();
  Camera& c = cams_[static_cast<size_t>(cam)];
  const uint64_t stamp = img.header().stamp_ns();
  if (c.last_estimate_ns != 0 && stamp < c.last_estimate_ns + static_cast<uint64_t>(p_.update_period_s * 1e9) &&
      stamp >= c.last_estimate_ns) {
    return;
  }
  c.last_estimate_ns = stamp;
  const int w = static_cast<int>(width), h = static_cast<int>(height);
  const color::YuyvView view(img.data().data(), w, h);
  const geometry::CameraMatrix cm = geometry::from_msg(img.camera_matrix(), w, h);
  std::string why;
  const color::FieldColor& e = c.tracker.on_image(view, cm, stamp, &why);
  c.image_stamp_ns = stamp;
  if (!e.field) diag(runtime::Severity::info, cam == 0 ? "no_field_upper" : "no_field_lower", why);
  publish_model(cam);
}

void FieldColorNode::publish_model(int camera)
{
  const Camera& c = cams_[static_cast<size_t>(camera)];
  const color::FieldColorModel& model = c.tracker.model();
  color::to_msg(model.state(), msg_);
  msg_.header().stamp_ns(runtime::now_ns());
  msg_.image_stamp_ns(c.image_stamp_ns);
  msg_.camera(static_cast<uint8_t>(camera));
  msg_.image_field(c.tracker.last_estimate().field);
  msg_.confident(model.confident());
  msg_.estimates(model.estimates());
  const auto n = static_cast<uint32_t>(c.boundaries.size());
  msg_.boundaries(n);
  msg_.boundary_valid_share(n ? static_cast<float>(c.valid_in_window) / static_cast<float>(n)
                              : std::numeric_limits<float>::quiet_NaN());
  pub_.publish(msg_);
}

}  // namespace naostack::field_color
