#include "monitor/foxglove/derived.hpp"

#include "monitor/foxglove/messages.hpp"
#include "nao.h"
#include "services/runtime/topics.hpp"
#include "tools/log/cdr_decode.hpp"

namespace naostack::foxglove {

namespace {

const char* const kCameras[2] = {"upper", "lower"};

// What a topic gives besides its cdr channel.
enum class Kind { none, thumbnail, camera_upper, camera_lower, boundary, visual_obstacles, obstacle_model, truth };

Kind kind_of(const std::string& topic)
{
  if (topic == topics::thumbnail.name) return Kind::thumbnail;
  if (topic == topics::camera_upper.name) return Kind::camera_upper;
  if (topic == topics::camera_lower.name) return Kind::camera_lower;
  if (topic == topics::field_boundary.name) return Kind::boundary;
  if (topic == topics::visual_obstacles.name) return Kind::visual_obstacles;
  if (topic == topics::obstacle_model.name) return Kind::obstacle_model;
  if (topic == topics::ground_truth.name) return Kind::truth;
  return Kind::none;
}

}  // namespace

struct Derived::Impl {
  Server& server;
  explicit Impl(Server& s) : server(s) {}

  // Per robot: its annotation channels (camera upper, lower, thumbnail upper, lower) and the
  // newest boundary and visual obstacles of each camera.
  struct Robot {
    std::vector<ChannelId> annotations;
    std::unique_ptr<nao::FieldBoundary> boundary[2];
    std::unique_ptr<nao::VisualObstacles> obstacles[2];
  };
  mutable std::mutex mu;
  std::map<std::string, Robot> robots;
  DerivedStats counters;

  ChannelId channel(const std::string& topic, const char* schema)
  {
    return server.add_channel({topic, "json", schema, json_schema(schema), "jsonschema"});
  }

  bool any_subscribed(const std::vector<ChannelId>& channels) const
  {
    for (auto ch : channels) {
      if (server.subscribed(ch)) return true;
    }
    return false;
  }

  template <class T> std::unique_ptr<T> decode(const std::string& type, const Payload& p)
  {
    auto out = std::make_unique<T>();
    if (logtool::decode_cdr(type, p->data(), static_cast<uint32_t>(p->size()), *out)) return out;
    std::lock_guard lock(mu);
    counters.malformed++;
    return nullptr;
  }

  void send(ChannelId ch, uint64_t ts, const std::string& text)
  {
    server.publish(ch, ts, std::make_shared<const std::vector<uint8_t>>(text.begin(), text.end()));
    std::lock_guard lock(mu);
    counters.converted++;
  }

  // Keeps a boundary or visual obstacles sample as the robot's newest of its camera and redraws.
  template <class T>
  void keep_and_annotate(const std::string& robot, const std::string& type, const Payload& p, uint64_t ts,
                         std::unique_ptr<T> (Robot::*slot)[2])
  {
    auto sample = decode<T>(type, p);
    if (!sample || sample->camera() > 1) return;
    const unsigned cam = sample->camera();
    const uint64_t stamp = sample->header().stamp_ns();
    {
      std::lock_guard lock(mu);
      (robots[robot].*slot)[cam] = std::move(sample);
    }
    annotate(robot, cam, stamp, ts);
  }

  // Draws the robot's newest boundary and obstacles of a camera on its annotation channels.
  void annotate(const std::string& robot, unsigned cam, uint64_t stamp_ns, uint64_t ts)
  {
    std::vector<ChannelId> ch;
    std::string cam_text, thumb_text;
    {
      std::lock_guard lock(mu);
      auto& r = robots[robot];
      ch = r.annotations;
      if (ch.size() != 4) return;
      const auto* b = r.boundary[cam].get();
      const auto* o = r.obstacles[cam].get();
      if (server.subscribed(ch[cam])) cam_text = image_annotations(b, o, 1, 1, stamp_ns);
      // A thumbnail pixel, shown twice as wide, stands for 16x8 camera pixels: 1/8 both ways.
      if (server.subscribed(ch[2 + cam])) thumb_text = image_annotations(b, o, 0.125, 0.125, stamp_ns);
    }
    if (!cam_text.empty()) send(ch[cam], ts, cam_text);
    if (!thumb_text.empty()) send(ch[2 + cam], ts, thumb_text);
  }
};

Derived::Derived(Server& server) : impl_(std::make_unique<Impl>(server))
{}
Derived::~Derived() = default;

std::vector<ChannelId> Derived::add(const std::string& robot, const std::string& topic)
{
  auto& im = *impl_;
  const std::string base = robot + "/foxglove/";
  std::vector<ChannelId> out;
  switch (kind_of(topic)) {
    case Kind::thumbnail:
      for (const char* cam : kCameras) out.push_back(im.channel(base + cam + "/thumbnail", kRawImage));
      break;
    case Kind::camera_upper:
      out.push_back(im.channel(base + "upper/image", kRawImage));
      break;
    case Kind::camera_lower:
      out.push_back(im.channel(base + "lower/image", kRawImage));
      break;
    case Kind::boundary: {
      for (const char* cam : kCameras) out.push_back(im.channel(base + cam + "/annotations", kImageAnnotations));
      for (const char* cam : kCameras)
        out.push_back(im.channel(base + cam + "/thumbnail_annotations", kImageAnnotations));
      std::lock_guard lock(im.mu);
      im.robots[robot].annotations = out;
      break;
    }
    case Kind::obstacle_model:
      out.push_back(im.channel(base + "obstacles", kSceneUpdate));
      break;
    case Kind::truth:
      out.push_back(im.channel(base + "ground_truth", kSceneUpdate));
      break;
    case Kind::visual_obstacles:  // drawn on the boundary's annotations
    case Kind::none:
      break;
  }
  return out;
}

void Derived::remove(const std::string& robot, const std::string& topic, const std::vector<ChannelId>& channels)
{
  for (auto ch : channels) impl_->server.remove_channel(ch);
  if (kind_of(topic) == Kind::boundary) {
    std::lock_guard lock(impl_->mu);
    impl_->robots.erase(robot);
  }
}

bool Derived::wanted(const std::string& robot, const std::string& topic, const std::vector<ChannelId>& channels) const
{
  if (kind_of(topic) == Kind::visual_obstacles) {
    std::vector<ChannelId> ann;
    {
      std::lock_guard lock(impl_->mu);
      auto it = impl_->robots.find(robot);
      if (it == impl_->robots.end()) return false;
      ann = it->second.annotations;
    }
    return impl_->any_subscribed(ann);
  }
  return impl_->any_subscribed(channels);
}

void Derived::convert(const std::string& robot, const std::string& topic, const std::string& type, const Payload& p,
                      const std::vector<ChannelId>& channels, uint64_t ts)
{
  auto& im = *impl_;
  switch (kind_of(topic)) {
    case Kind::thumbnail:
      if (auto t = im.decode<nao::Thumbnail>(type, p); t && t->camera() < 2 && channels.size() == 2)
        im.send(channels[t->camera()], ts, thumbnail_image(*t, robot));
      break;
    case Kind::camera_upper:
    case Kind::camera_lower:
      if (auto i = im.decode<nao::CameraImage>(type, p); i && !channels.empty())
        im.send(channels[0], ts, camera_image(*i, robot));
      break;
    case Kind::boundary:
      im.keep_and_annotate<nao::FieldBoundary>(robot, type, p, ts, &Impl::Robot::boundary);
      break;
    case Kind::visual_obstacles:
      im.keep_and_annotate<nao::VisualObstacles>(robot, type, p, ts, &Impl::Robot::obstacles);
      break;
    case Kind::obstacle_model:
      if (auto m = im.decode<nao::ObstacleModel>(type, p); m && !channels.empty())
        im.send(channels[0], ts, obstacle_scene(*m, robot));
      break;
    case Kind::truth:
      if (auto g = im.decode<nao::GroundTruth>(type, p); g && !channels.empty())
        im.send(channels[0], ts, ground_truth_scene(*g, robot));
      break;
    case Kind::none:
      break;
  }
}

DerivedStats Derived::stats() const
{
  std::lock_guard lock(impl_->mu);
  return impl_->counters;
}

}  // namespace naostack::foxglove
