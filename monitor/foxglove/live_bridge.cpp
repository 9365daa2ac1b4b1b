#include "monitor/foxglove/live_bridge.hpp"

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "monitor/foxglove/messages.hpp"
#include "nao.h"
#include "services/logger/raw_dds.hpp"
#include "services/runtime/topics.hpp"
#include "tools/log/cdr_decode.hpp"
#include "tools/log/schema.hpp"

namespace fdds = eprosima::fastdds::dds;

namespace naostack::foxglove {

namespace {

using Guid = std::array<uint8_t, 16>;

Guid guid_of(const eprosima::fastrtps::rtps::GUID_t& g)
{
  Guid out;
  std::memcpy(out.data(), g.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, g.entityId.value, 4);
  return out;
}

uint64_t wall_ns()
{
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

const char* const kCameras[2] = {"upper", "lower"};

// What a topic adds besides its cdr channel.
enum class Extra { none, thumbnail, camera_upper, camera_lower, boundary, obstacles_vision, obstacle_model, truth };

Extra extra_of(const std::string& topic)
{
  if (topic == topics::thumbnail.name) return Extra::thumbnail;
  if (topic == topics::camera_upper.name) return Extra::camera_upper;
  if (topic == topics::camera_lower.name) return Extra::camera_lower;
  if (topic == topics::field_boundary.name) return Extra::boundary;
  if (topic == topics::visual_obstacles.name) return Extra::obstacles_vision;
  if (topic == topics::obstacle_model.name) return Extra::obstacle_model;
  if (topic == topics::ground_truth.name) return Extra::truth;
  return Extra::none;
}

size_t topic_index(std::string_view name)
{
  for (size_t i = 0; i < std::size(topics::table); ++i) {
    if (name == topics::table[i].name) return i;
  }
  return std::size(topics::table);
}

}  // namespace

struct LiveBridge::Impl : public fdds::DomainParticipantListener {
  Server& server;
  std::string idl;

  // One robot's topic: the writers that publish it and the channels made for it.
  struct Stream {
    int writers = 0;
    ChannelId cdr = 0;
    std::vector<ChannelId> extra;  // foxglove.* channels, see add_stream
  };
  struct Writer {
    std::string robot;
    size_t topic;
  };
  // Per robot, for the annotations: the newest boundary and visual obstacles of each camera.
  struct RobotView {
    std::unique_ptr<nao::FieldBoundary> boundary[2];
    std::unique_ptr<nao::VisualObstacles> obstacles[2];
  };

  mutable std::mutex mu;  // writers, streams, stats
  std::map<Guid, Writer> writers;
  std::map<std::pair<std::string, size_t>, Stream> streams;  // (robot, topic index)
  LiveStats counters;
  eprosima::fastrtps::rtps::GuidPrefix_t own;  // the watcher's: not a robot

  // The converter's mailbox: one pending sample per (robot, topic).
  struct Pending {
    std::string robot;
    size_t topic;
    Payload cdr;
    std::vector<ChannelId> channels;
  };
  std::mutex conv_mu;
  std::condition_variable conv_cv;
  std::map<std::pair<std::string, size_t>, Pending> pending;
  bool stopping = false;
  std::map<std::string, RobotView> views;  // converter thread only
  std::thread converter;

  // The raw readers' sinks, one per topic.
  struct Sink : logger::RawSink {
    Impl* impl = nullptr;
    size_t topic = 0;
    std::vector<uint8_t> bytes;
    void on_payload(const uint8_t* data, uint32_t size) override { bytes.assign(data, data + size); }
    void on_taken(bool valid, const fdds::SampleInfo& info) override
    {
      if (valid) impl->on_sample(topic, info, bytes);
    }
  };
  std::vector<std::unique_ptr<Sink>> sinks;
  fdds::DomainParticipant* watcher = nullptr;
  std::unique_ptr<logger::RawParticipant> raw;

  Impl(Server& s, std::string idl_text) : server(s), idl(std::move(idl_text)) {}

  const topics::TopicSpec& spec(size_t i) const { return topics::table[i]; }

  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override
  {
    using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    const auto& d = info.info;
    const auto& g = d.guid();
    if (g.guidPrefix == own) return;
    const Guid key = guid_of(g);
    std::lock_guard lock(mu);
    if (info.status == Status::DISCOVERED_WRITER) {
      const std::string topic = d.topicName().to_string();
      const size_t index = topic_index(topic);
      if (index == std::size(topics::table) || d.typeName().to_string() != spec(index).type || writers.count(key))
        return;
      const auto names = d.m_qos.m_partition.names();
      const std::string robot = names.empty() || names[0].empty() ? "_" : names[0];
      writers[key] = {robot, index};
      auto& s = streams[{robot, index}];
      if (s.writers++ == 0) add_stream(robot, index, s);
    } else if (info.status == Status::REMOVED_WRITER) {
      auto it = writers.find(key);
      if (it == writers.end()) return;
      auto st = streams.find({it->second.robot, it->second.topic});
      writers.erase(it);
      if (st == streams.end() || --st->second.writers > 0) return;
      server.remove_channel(st->second.cdr);
      for (auto ch : st->second.extra) server.remove_channel(ch);
      streams.erase(st);
      count();
    }
  }

  // mu held.
  void count()
  {
    std::map<std::string, int> robots;
    size_t channels = 0;
    for (const auto& [k, s] : streams) {
      robots[k.first]++;
      channels += 1 + s.extra.size();
    }
    counters.robots = robots.size();
    counters.channels = channels;
  }

  ChannelId json_channel(const std::string& topic, const char* schema)
  {
    return server.add_channel({topic, "json", schema, json_schema(schema), "jsonschema"});
  }

  // mu held: the channels of a robot's topic.
  void add_stream(const std::string& robot, size_t i, Stream& s)
  {
    const auto schema = logtool::topic_schema(spec(i).type, idl);
    s.cdr = server.add_channel(
        {robot + "/" + spec(i).name, logtool::kMessageEncoding, schema.name, schema.data, schema.encoding});
    const std::string base = robot + "/foxglove/";
    switch (extra_of(spec(i).name)) {
      case Extra::thumbnail:
        for (const char* cam : kCameras) s.extra.push_back(json_channel(base + cam + "/thumbnail", kRawImage));
        break;
      case Extra::camera_upper:
        s.extra.push_back(json_channel(base + "upper/image", kRawImage));
        break;
      case Extra::camera_lower:
        s.extra.push_back(json_channel(base + "lower/image", kRawImage));
        break;
      case Extra::boundary:
        // [camera annotations upper, lower, thumbnail annotations upper, lower]
        for (const char* cam : kCameras)
          s.extra.push_back(json_channel(base + cam + "/annotations", kImageAnnotations));
        for (const char* cam : kCameras)
          s.extra.push_back(json_channel(base + cam + "/thumbnail_annotations", kImageAnnotations));
        break;
      case Extra::obstacle_model:
        s.extra.push_back(json_channel(base + "obstacles", kSceneUpdate));
        break;
      case Extra::truth:
        s.extra.push_back(json_channel(base + "ground_truth", kSceneUpdate));
        break;
      case Extra::obstacles_vision:  // drawn with the boundary's annotations
      case Extra::none:
        break;
    }
    count();
  }

  void on_sample(size_t topic, const fdds::SampleInfo& info, const std::vector<uint8_t>& bytes)
  {
    const Guid key = guid_of(eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle));
    const uint64_t now = wall_ns();
    ChannelId cdr = 0;
    std::vector<ChannelId> extra;
    std::string robot;
    bool convert = false;
    {
      std::lock_guard lock(mu);
      auto w = writers.find(key);
      if (w == writers.end()) {
        counters.unknown_writer++;
        return;
      }
      robot = w->second.robot;
      auto st = streams.find({robot, topic});
      if (st == streams.end()) return;
      cdr = st->second.cdr;
      extra = st->second.extra;
      if (server.subscribed(cdr)) counters.samples++;
      for (auto ch : extra) convert = convert || server.subscribed(ch);
      // Visual obstacles have no channel of their own but are drawn on the boundary's.
      if (extra_of(spec(topic).name) == Extra::obstacles_vision) {
        auto b = streams.find({robot, topic_index(topics::field_boundary.name)});
        if (b != streams.end()) {
          for (auto ch : b->second.extra) convert = convert || server.subscribed(ch);
        }
      }
    }
    const bool forward = server.subscribed(cdr);
    if (!forward && !convert) return;
    auto payload = std::make_shared<const std::vector<uint8_t>>(bytes);
    if (forward) server.publish(cdr, now, payload);
    if (convert) {
      std::lock_guard lock(conv_mu);
      auto& p = pending[{robot, topic}];
      if (p.cdr) {
        std::lock_guard l2(mu);
        counters.conversions_skipped++;
      }
      p = {robot, topic, payload, extra};
      conv_cv.notify_one();
    }
  }

  template <class T> std::unique_ptr<T> decode(size_t topic, const Payload& p)
  {
    auto out = std::make_unique<T>();
    if (logtool::decode_cdr(spec(topic).type, p->data(), static_cast<uint32_t>(p->size()), *out)) return out;
    std::lock_guard lock(mu);
    counters.malformed++;
    return nullptr;
  }

  void send(ChannelId ch, const std::string& text)
  {
    server.publish(ch, wall_ns(), std::make_shared<const std::vector<uint8_t>>(text.begin(), text.end()));
    std::lock_guard lock(mu);
    counters.converted++;
  }

  // The boundary's channels of the robot (camera annotations upper, lower, thumbnail ones).
  std::vector<ChannelId> boundary_channels(const std::string& robot)
  {
    std::lock_guard lock(mu);
    auto st = streams.find({robot, topic_index(topics::field_boundary.name)});
    return st != streams.end() ? st->second.extra : std::vector<ChannelId>{};
  }

  void annotate(const std::string& robot, unsigned cam, uint64_t stamp_ns)
  {
    const auto ch = boundary_channels(robot);
    if (ch.size() != 4 || cam > 1) return;
    auto& v = views[robot];
    const auto* b = v.boundary[cam].get();
    const auto* o = v.obstacles[cam].get();
    if (server.subscribed(ch[cam])) send(ch[cam], image_annotations(b, o, 1, 1, stamp_ns));
    // A thumbnail pixel, shown twice as wide, stands for 16x8 camera pixels: 1/8 in both directions.
    if (server.subscribed(ch[2 + cam])) send(ch[2 + cam], image_annotations(b, o, 0.125, 0.125, stamp_ns));
  }

  void convert(const Pending& p)
  {
    switch (extra_of(spec(p.topic).name)) {
      case Extra::thumbnail:
        if (auto t = decode<nao::Thumbnail>(p.topic, p.cdr); t && t->camera() < 2 && p.channels.size() == 2)
          send(p.channels[t->camera()], thumbnail_image(*t, p.robot));
        break;
      case Extra::camera_upper:
      case Extra::camera_lower:
        if (auto i = decode<nao::CameraImage>(p.topic, p.cdr); i && !p.channels.empty())
          send(p.channels[0], camera_image(*i, p.robot));
        break;
      case Extra::boundary:
        if (auto b = decode<nao::FieldBoundary>(p.topic, p.cdr); b && b->camera() < 2) {
          const unsigned cam = b->camera();
          const uint64_t stamp = b->header().stamp_ns();
          views[p.robot].boundary[cam] = std::move(b);
          annotate(p.robot, cam, stamp);
        }
        break;
      case Extra::obstacles_vision:
        if (auto o = decode<nao::VisualObstacles>(p.topic, p.cdr); o && o->camera() < 2) {
          const unsigned cam = o->camera();
          const uint64_t stamp = o->header().stamp_ns();
          views[p.robot].obstacles[cam] = std::move(o);
          annotate(p.robot, cam, stamp);
        }
        break;
      case Extra::obstacle_model:
        if (auto m = decode<nao::ObstacleModel>(p.topic, p.cdr); m && !p.channels.empty())
          send(p.channels[0], obstacle_scene(*m, p.robot));
        break;
      case Extra::truth:
        if (auto g = decode<nao::GroundTruth>(p.topic, p.cdr); g && !p.channels.empty())
          send(p.channels[0], ground_truth_scene(*g, p.robot));
        break;
      case Extra::none:
        break;
    }
  }

  void convert_loop()
  {
    std::unique_lock lock(conv_mu);
    while (!stopping) {
      if (pending.empty()) {
        conv_cv.wait(lock);
        continue;
      }
      Pending p = std::move(pending.begin()->second);
      pending.erase(pending.begin());
      lock.unlock();
      convert(p);
      lock.lock();
    }
  }
};

LiveBridge::LiveBridge(fdds::DomainParticipant* like, Server& server, const std::string& idl_text)
    : impl_(std::make_unique<Impl>(server, idl_text))
{
  auto& im = *impl_;
  // A participant of its own that hears every writer's discovery from its start (partition and
  // GUID: which robot a sample is from), with the QoS (transports, peers) of `like`.
  fdds::DomainParticipantQos qos = like->get_qos();
  qos.name("naostack-foxglove-discovery");
  im.watcher = fdds::DomainParticipantFactory::get_instance()->create_participant(like->get_domain_id(), qos, &im,
                                                                                  fdds::StatusMask::none());
  if (!im.watcher) throw std::runtime_error("foxglove bridge: could not create its DDS discovery participant");
  try {
    im.raw = std::make_unique<logger::RawParticipant>(like, "naostack-foxglove", "*");
    im.own = im.watcher->guid().guidPrefix;
    for (size_t i = 0; i < std::size(topics::table); ++i) {
      auto sink = std::make_unique<Impl::Sink>();
      sink->impl = &im;
      sink->topic = i;
      im.raw->add_reader(topics::table[i].name, topics::table[i].type, topics::table[i].profile, *sink);
      im.sinks.push_back(std::move(sink));
    }
  } catch (...) {
    im.raw.reset();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(im.watcher);
    throw;
  }
  im.converter = std::thread([&im] { im.convert_loop(); });
}

LiveBridge::~LiveBridge()
{
  auto& im = *impl_;
  im.raw->close();
  {
    std::lock_guard lock(im.conv_mu);
    im.stopping = true;
    im.conv_cv.notify_all();
  }
  im.converter.join();
  im.raw.reset();
  im.watcher->set_listener(nullptr);
  fdds::DomainParticipantFactory::get_instance()->delete_participant(im.watcher);
}

LiveStats LiveBridge::stats() const
{
  std::lock_guard lock(impl_->mu);
  return impl_->counters;
}

}  // namespace naostack::foxglove
