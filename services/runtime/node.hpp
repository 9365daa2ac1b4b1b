// The one way to write a naostack service: a Node declares, in its constructor,
//   - its outputs:    publish(topics::x)               (type and QoS profile from the topic table)
//   - its inputs:     subscribe(topics::x, handler)
//   - its parameters: declare(table)                   (a ParamTable: keys, limits, units, meaning;
//                                                       values from config/<node>.yaml)
//   - its timers:     every(period, fn, "what")
// and the runtime does the rest: participant from a profile, the robot's partition, per-topic
// rates and handler times (published as nao/service_status at 1 Hz), QoS problems reported,
// handlers of one node never run concurrently, clean shutdown. What a node declared is its
// description (naostack-node --describe). It speaks on stderr through diag().
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "nao.h"
#include "nao_reflect.hpp"
#include "services/runtime/clock.hpp"
#include "services/runtime/description.hpp"
#include "services/runtime/diagnostics.hpp"
#include "services/runtime/param_table.hpp"
#include "services/runtime/params.hpp"
#include "services/runtime/participant.hpp"
#include "services/runtime/robot_identity.hpp"
#include "services/runtime/topics.hpp"

namespace naostack::runtime {

class AnyPublication;
class AnySubscription;

// An input a node can close: once close() returns, its handler is not running and never runs
// again (Node::shutdown closes every input before it destroys any endpoint, so no handler can
// publish on a writer that is being deleted).
class ClosableInput {
public:
  virtual ~ClosableInput() = default;
  virtual void close() = 0;
};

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
  // naostack-node --describe: the node is constructed only to record what it declares. Its
  // timers do not run, and a node with hardware, sockets, files or threads of its own leaves them
  // alone (Node::describing()).
  bool describe_only = false;
};

using nao::reflect::type_name_of;

// A typed output. publish() never blocks on best-effort profiles and does not allocate for
// bounded types.
template <class T> class Publication {
public:
  // `profile` empty: the topic's own.
  Publication(Participant& p, const topics::Topic<T>& topic, const std::string& profile, TopicCounter& counter)
      : participant_(p), counter_(counter), listener_(p.events(), topic.name)
  {
    writer_ = p.create_writer(topic.name, type_name_of<T>(), profile.empty() ? topic.profile : profile, &listener_);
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
template <class T> class Subscription : public EventReaderListener, public ClosableInput {
public:
  using Handler = std::function<void(const T&, const eprosima::fastdds::dds::SampleInfo&)>;
  // `profile` empty: the topic's own; `partition` empty: the robot's own, "*": every robot.
  Subscription(Participant& p, const topics::Topic<T>& topic, const std::string& profile, TopicCounter& counter,
               std::mutex& node_mutex, Handler handler, const std::string& partition)
      : EventReaderListener(p.events(), topic.name), participant_(p), counter_(counter), node_mutex_(node_mutex),
        handler_(std::move(handler)), sample_(std::make_unique<T>())
  {
    reader_ =
        p.create_reader(topic.name, type_name_of<T>(), profile.empty() ? topic.profile : profile, this, partition);
  }
  ~Subscription() override
  {
    close();
    participant_.destroy(reader_);
  }
  // Waits for a handler that is running (it holds the node's lock) and stops the next ones.
  void close() override
  {
    std::lock_guard lock(node_mutex_);
    closed_ = true;
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override
  {
    eprosima::fastdds::dds::SampleInfo info;
    while (!closed_ && reader->take_next_sample(sample_.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      counter_.count++;
      std::lock_guard lock(node_mutex_);
      if (closed_) return;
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
  std::atomic<bool> closed_{false};  // set under node_mutex_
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
  // What the node declared while it was constructed (naostack-node --describe).
  const NodeDescription& description() const { return description_; }

protected:
  // Called first by shutdown(): a node with threads of its own stops and joins them here.
  virtual void on_shutdown() {}

  // An output: type and QoS profile from the topic table (`profile` names another one).
  template <class T> Publication<T>& publish(const topics::Topic<T>& topic, const std::string& profile = "")
  {
    const std::string prof = profile_for(topic, profile);
    auto pub = std::make_shared<Publication<T>>(participant_, topic, prof, counter(topic.name, true));
    auto& ref = *pub;
    writers_.push_back(pub);
    record_output(topic.name, type_name_of<T>(), prof);
    return ref;
  }
  // An input: the handler runs for every valid sample, under the node's lock. `partition` "*"
  // reads every robot (the monitor), "" the node's own robot.
  template <class T>
  Subscription<T>& subscribe(const topics::Topic<T>& topic, std::type_identity_t<std::function<void(const T&)>> handler,
                             const std::string& profile = "", const std::string& partition = "")
  {
    return subscribe_info<T>(
        topic, [h = std::move(handler)](const T& s, const eprosima::fastdds::dds::SampleInfo&) { h(s); }, profile,
        partition);
  }
  // As subscribe(), with the DDS sample info (source timestamp, publication handle).
  template <class T>
  Subscription<T>& subscribe_info(const topics::Topic<T>& topic,
                                  std::type_identity_t<typename Subscription<T>::Handler> handler,
                                  const std::string& profile = "", const std::string& partition = "")
  {
    const std::string prof = profile_for(topic, profile);
    auto sub = std::make_shared<Subscription<T>>(participant_, topic, prof, counter(topic.name, false), mutex_,
                                                 std::move(handler), partition);
    auto& ref = *sub;
    readers_.push_back(sub);
    record_input(topic.name, type_name_of<T>(), prof, partition);
    return ref;
  }
  // The robot's identity: the one place a node takes its team and player number from
  // (nao/identity, written by the identity node; no node keeps those keys of its own). Until the
  // first sample, numbers and revision are 0. `changed` runs under the node's lock after every
  // new identity; identity() is read under that lock too (in handlers and timers).
  void follow_identity(std::function<void()> changed = {});
  const RobotIdentity& identity() const { return identity_; }
  // Endpoints of a type chosen at run time (generic tools, the logger).
  AnyPublication& publish_any(const std::string& topic, const nao::reflect::TypeInfo& type,
                              const std::string& profile = "");
  AnySubscription& subscribe_any(const std::string& topic, const nao::reflect::TypeInfo& type,
                                 std::function<void(const void*, const eprosima::fastdds::dds::SampleInfo&)> handler,
                                 const std::string& profile = "", const std::string& partition = "");
  // The node's parameters as its table declares them, read from config/<node>.yaml (overlays
  // applied) and checked; recorded for --describe. A node may declare several tables.
  template <class S> S declare(const ParamTable<S>& table)
  {
    S values = table.read(params_);
    for (auto& p : table.describe(&values)) description_.params.push_back(std::move(p));
    return values;
  }
  const Params& params() const { return params_; }
  // Calls fn every period (with the node's lock held) until shutdown; `what` for --describe.
  void every(std::chrono::nanoseconds period, std::function<void()> fn, const std::string& what = "");
  // On stderr as "[node] warning: message", at most once a second per key (diagnostics.hpp).
  void diag(Severity severity, std::string_view key, std::string_view message)
  {
    diagnostics_.report(severity, key, message);
  }
  // As diag(), the message built only when it is printed (hot paths).
  void diag(Severity severity, std::string_view key, const std::function<std::string()>& make)
  {
    diagnostics_.report(severity, key, make);
  }
  Diagnostics& diagnostics() { return diagnostics_; }
  // An input the node reads through a reader of its own (the logger's raw readers), for
  // --describe and the stack check.
  void declare_input(const std::string& topic, const std::string& type, const std::string& profile,
                     const std::string& partition = "")
  {
    record_input(topic, type, profile, partition);
  }
  // True while naostack-node --describe constructs the node: leave hardware, sockets, files and
  // threads alone (the endpoints, parameters and timers are recorded as always).
  bool describing() const { return describe_only_; }
  // The lock handlers and timers run under, for a node's own threads.
  std::mutex& mutex() { return mutex_; }

private:
  template <class T> std::string profile_for(const topics::Topic<T>& topic, const std::string& profile) const
  {
    return profile.empty() ? topic.profile : profile;
  }
  std::string profile_for(const std::string& topic, const std::string& profile) const;
  void record_input(const std::string& topic, const std::string& type, const std::string& profile,
                    const std::string& partition);
  void record_output(const std::string& topic, const std::string& type, const std::string& profile);
  TopicCounter& counter(const std::string& topic, bool output);
  void publish_status();

  Participant& participant_;
  Params& params_;
  std::string name_;
  bool describe_only_ = false;
  NodeDescription description_;
  Diagnostics diagnostics_;
  std::mutex mutex_;
  // Inputs and outputs apart: shutdown closes and removes every input before any output, so a
  // handler running on a DDS thread never publishes on a deleted writer.
  std::vector<std::shared_ptr<ClosableInput>> readers_;
  std::vector<std::shared_ptr<void>> writers_;
  std::vector<std::unique_ptr<TopicCounter>> counters_;
  std::mutex counters_mu_;

  struct Timer;
  std::vector<std::unique_ptr<Timer>> timers_;
  std::mutex timers_mu_;
  std::condition_variable timers_cv_;
  bool stopping_ = false;

  RobotIdentity identity_;
  uint64_t start_ns_ = now_ns();
  uint64_t last_status_ns_ = 0;
  std::unique_ptr<Publication<nao::ServiceStatus>> status_pub_;
  std::unique_ptr<TopicCounter> status_counter_;
};

}  // namespace naostack::runtime
