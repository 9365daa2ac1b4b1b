// The one way to write a naostack service: a Node declares, in its constructor,
//   - its outputs:    publish<T>(topic)               (QoS profile from the topic table, or named)
//   - its inputs:     subscribe<T>(topic, handler)
//   - its parameters: param<T>(key)                   (from config/<node>.yaml, validated)
//   - its timers:     every(period, fn)
// and the runtime does the rest: participant from a profile, the robot's partition, per-topic
// rates and handler times (published as nao/service_status at 1 Hz), QoS problems reported,
// handlers of one node never run concurrently, clean shutdown.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "nao.h"
#include "nao_reflect.hpp"
#include "services/runtime/clock.hpp"
#include "services/runtime/params.hpp"
#include "services/runtime/participant.hpp"
#include "services/runtime/topics.hpp"

namespace naostack::runtime {

class AnyPublication;
class AnySubscription;

// Counters of one topic of one node; written by the endpoint, read by the status timer.
struct TopicCounter {
  std::string topic;
  bool output = false;
  std::atomic<uint64_t> count{0};
  std::atomic<uint64_t> handler_ns_sum{0};
  std::atomic<uint64_t> handler_ns_max{0};
  // Status timer's view, to turn counts into rates.
  uint64_t last_count = 0;
  uint64_t last_handler_ns_sum = 0;
  void add_handler_time(uint64_t ns)
  {
    handler_ns_sum += ns;
    uint64_t prev = handler_ns_max.load();
    while (ns > prev && !handler_ns_max.compare_exchange_weak(prev, ns)) {
    }
  }
};

// What the host gives a node.
struct NodeContext {
  Participant& participant;
  Params& params;
  std::string node_name;
  bool publish_status = true;
};

using nao::reflect::type_name_of;

// A typed output. publish() never blocks on best-effort profiles and does not allocate for
// bounded types.
template <class T> class Publication {
public:
  Publication(Participant& p, const std::string& topic, const std::string& profile, TopicCounter& counter)
      : participant_(p), counter_(counter), listener_(p.events(), topic)
  {
    writer_ = p.create_writer(topic, type_name_of<T>(), profile, &listener_);
  }
  ~Publication() { participant_.destroy(writer_); }
  Publication(const Publication&) = delete;
  Publication& operator=(const Publication&) = delete;

  // Sets header.seq (and header.stamp_ns when it is 0) and writes. False if DDS refused it.
  bool publish(T& sample)
  {
    auto& h = sample.header();
    h.seq(++seq_);
    if (h.stamp_ns() == 0) h.stamp_ns(now_ns());
    counter_.count++;
    return writer_->write(&sample);
  }
  eprosima::fastdds::dds::DataWriter* writer() { return writer_; }
  size_t matched() const
  {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return static_cast<size_t>(s.current_count);
  }

private:
  Participant& participant_;
  TopicCounter& counter_;
  EventWriterListener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  uint32_t seq_ = 0;
};

// A typed input: the handler is called for every valid sample, with the node's lock held.
template <class T> class Subscription : public EventReaderListener {
public:
  using Handler = std::function<void(const T&, const eprosima::fastdds::dds::SampleInfo&)>;
  Subscription(Participant& p, const std::string& topic, const std::string& profile, TopicCounter& counter,
               std::mutex& node_mutex, Handler handler, const std::string& partition)
      : EventReaderListener(p.events(), topic), participant_(p), counter_(counter), node_mutex_(node_mutex),
        handler_(std::move(handler)), sample_(std::make_unique<T>())
  {
    reader_ = p.create_reader(topic, type_name_of<T>(), profile, this, partition);
  }
  ~Subscription() override { participant_.destroy(reader_); }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override
  {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(sample_.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      counter_.count++;
      std::lock_guard lock(node_mutex_);
      const uint64_t t0 = now_ns();
      handler_(*sample_, info);
      counter_.add_handler_time(now_ns() - t0);
    }
  }
  eprosima::fastdds::dds::DataReader* reader() { return reader_; }

private:
  Participant& participant_;
  TopicCounter& counter_;
  std::mutex& node_mutex_;
  Handler handler_;
  std::unique_ptr<T> sample_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

class Node {
public:
  explicit Node(NodeContext& ctx);
  virtual ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  const std::string& robot() const { return participant_.robot(); }
  Participant& participant() { return participant_; }
  // Stops timers and removes every endpoint; the host calls it before destroying the node, so
  // no handler runs while the derived class is being torn down. Idempotent.
  void shutdown();
  // This node's counters as published on nao/service_status.
  nao::ServiceStatus status();

protected:
  // Called first by shutdown(): a node with threads of its own stops and joins them here.
  virtual void on_shutdown() {}

  template <class T> Publication<T>& publish(const std::string& topic, const std::string& profile = "")
  {
    auto pub = std::make_shared<Publication<T>>(participant_, topic, profile_for(topic, profile), counter(topic, true));
    auto& ref = *pub;
    endpoints_.push_back(pub);
    return ref;
  }
  template <class T>
  Subscription<T>& subscribe(const std::string& topic, std::function<void(const T&)> handler,
                             const std::string& profile = "", const std::string& partition = "")
  {
    return subscribe_info<T>(
        topic, [h = std::move(handler)](const T& s, const eprosima::fastdds::dds::SampleInfo&) { h(s); }, profile,
        partition);
  }
  // As subscribe(), with the DDS sample info (source timestamp, publication handle).
  template <class T>
  Subscription<T>& subscribe_info(const std::string& topic, typename Subscription<T>::Handler handler,
                                  const std::string& profile = "", const std::string& partition = "")
  {
    auto sub = std::make_shared<Subscription<T>>(participant_, topic, profile_for(topic, profile),
                                                 counter(topic, false), mutex_, std::move(handler), partition);
    auto& ref = *sub;
    endpoints_.push_back(sub);
    return ref;
  }
  // Endpoints of a type chosen at run time (generic tools, the logger).
  AnyPublication& publish_any(const std::string& topic, const nao::reflect::TypeInfo& type,
                              const std::string& profile = "");
  AnySubscription& subscribe_any(const std::string& topic, const nao::reflect::TypeInfo& type,
                                 std::function<void(const void*, const eprosima::fastdds::dds::SampleInfo&)> handler,
                                 const std::string& profile = "", const std::string& partition = "");
  template <class T> T param(const std::string& key) const { return params_.get<T>(key); }
  const Params& params() const { return params_; }
  // Calls fn every period (with the node's lock held) until shutdown.
  void every(std::chrono::nanoseconds period, std::function<void()> fn);
  // The lock handlers and timers run under, for a node's own threads.
  std::mutex& mutex() { return mutex_; }

private:
  std::string profile_for(const std::string& topic, const std::string& profile) const;
  TopicCounter& counter(const std::string& topic, bool output);
  void publish_status();

  Participant& participant_;
  Params& params_;
  std::string name_;
  std::mutex mutex_;
  std::vector<std::shared_ptr<void>> endpoints_;
  std::vector<std::unique_ptr<TopicCounter>> counters_;
  std::mutex counters_mu_;

  struct Timer;
  std::vector<std::unique_ptr<Timer>> timers_;
  std::mutex timers_mu_;
  std::condition_variable timers_cv_;
  bool stopping_ = false;

  uint64_t start_ns_ = now_ns();
  uint64_t last_status_ns_ = 0;
  std::unique_ptr<Publication<nao::ServiceStatus>> status_pub_;
  std::unique_ptr<TopicCounter> status_counter_;
};

}  // namespace naostack::runtime
