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

#include "monitor/foxglove/derived.hpp"
#include "services/logger/raw_dds.hpp"
#include "services/runtime/topics.hpp"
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
  Derived derived{server};

  // One robot's topic: the writers that publish it and the channels made for it.
  struct Stream {
    int writers = 0;
    ChannelId cdr = 0;
    std::vector<ChannelId> extra;  // foxglove.* channels (Derived::add)
  };
  struct Writer {
    std::string robot;
    size_t topic;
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
  std::pair<std::string, size_t> last_converted;  // converter thread only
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
      derived.remove(st->first.first, spec(st->first.second).name, st->second.extra);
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

  // mu held: the channels of a robot's topic.
  void add_stream(const std::string& robot, size_t i, Stream& s)
  {
    const auto schema = logtool::topic_schema(spec(i).type, idl);
    s.cdr = server.add_channel(
        {robot + "/" + spec(i).name, logtool::kMessageEncoding, schema.name, schema.data, schema.encoding});
    s.extra = derived.add(robot, spec(i).name);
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
    }
    convert = derived.wanted(robot, spec(topic).name, extra);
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

  void convert_loop()
  {
    std::unique_lock lock(conv_mu);
    while (!stopping) {
      if (pending.empty()) {
        conv_cv.wait(lock);
        continue;
      }
      // Round robin over the pending channels: a camera image that is always pending (its
      // conversion is the slowest) must not starve the others.
      auto it = pending.upper_bound(last_converted);
      if (it == pending.end()) it = pending.begin();
      last_converted = it->first;
      Pending p = std::move(it->second);
      pending.erase(it);
      lock.unlock();
      derived.convert(p.robot, spec(p.topic).name, spec(p.topic).type, p.cdr, p.channels, wall_ns());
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
  const auto d = impl_->derived.stats();
  std::lock_guard lock(impl_->mu);
  LiveStats s = impl_->counters;
  s.converted = d.converted;
  s.malformed = d.malformed;
  return s;
}

}  // namespace naostack::foxglove
