// Endpoints for a type known only at run time (by its name in the type table): for generic
// tools (naostack-topic), the logger and tests that cover every type.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "nao_reflect.hpp"
#include "services/runtime/node.hpp"

namespace naostack::runtime {

class AnyPublication {
public:
  AnyPublication(Participant& p, const std::string& topic, const nao::reflect::TypeInfo& type,
                 const std::string& profile, TopicCounter* counter = nullptr)
      : participant_(p), type_(type), counter_(counter), listener_(p.events(), topic)
  {
    writer_ = p.create_writer(topic, type.name, profile, &listener_);
  }
  ~AnyPublication() { participant_.destroy(writer_); }
  // Sets the header (seq counted here; stamp now when 0) for topic types, then writes.
  bool publish(void* sample)
  {
    if (type_.set_header) {
      uint64_t stamp = 0;
      uint32_t seq = 0;
      type_.get_header(sample, stamp, seq);
      type_.set_header(sample, stamp ? stamp : now_ns(), ++seq_);
    }
    if (counter_) counter_->count++;
    return writer_->write(sample);
  }
  const nao::reflect::TypeInfo& type() const { return type_; }
  eprosima::fastdds::dds::DataWriter* writer() { return writer_; }

private:
  Participant& participant_;
  const nao::reflect::TypeInfo& type_;
  TopicCounter* counter_;
  EventWriterListener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  uint32_t seq_ = 0;
};

class AnySubscription : public EventReaderListener, public ClosableInput {
public:
  using Handler = std::function<void(const void* sample, const eprosima::fastdds::dds::SampleInfo&)>;
  AnySubscription(Participant& p, const std::string& topic, const nao::reflect::TypeInfo& type,
                  const std::string& profile, Handler handler, const std::string& partition = "",
                  std::mutex* lock = nullptr, TopicCounter* counter = nullptr)
      : EventReaderListener(p.events(), topic), participant_(p), type_(type), handler_(std::move(handler)), lock_(lock),
        counter_(counter), sample_(type.create(), type.destroy)
  {
    reader_ = p.create_reader(topic, type.name, profile, this, partition);
  }
  ~AnySubscription() override
  {
    close();
    participant_.destroy(reader_);
  }
  // With a lock: waits for a running handler; without one the handler may still be finishing.
  void close() override
  {
    if (lock_) {
      std::lock_guard g(*lock_);
      closed_ = true;
    } else {
      closed_ = true;
    }
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override
  {
    eprosima::fastdds::dds::SampleInfo info;
    while (!closed_ && reader->take_next_sample(sample_.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (counter_) counter_->count++;
      const uint64_t t0 = now_ns();
      if (lock_) {
        std::lock_guard g(*lock_);
        if (closed_) return;
        handler_(sample_.get(), info);
      } else {
        handler_(sample_.get(), info);
      }
      if (counter_) counter_->add_handler_time(now_ns() - t0);
    }
  }
  const nao::reflect::TypeInfo& type() const { return type_; }
  eprosima::fastdds::dds::DataReader* reader() { return reader_; }

private:
  Participant& participant_;
  const nao::reflect::TypeInfo& type_;
  Handler handler_;
  std::mutex* lock_;
  TopicCounter* counter_;
  std::unique_ptr<void, void (*)(void*)> sample_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::atomic<bool> closed_{false};
};

}  // namespace naostack::runtime
