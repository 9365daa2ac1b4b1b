#include "services/logger/raw_dds.hpp"

#include <cstring>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "nao_reflect.hpp"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace naostack::logger {

RawType::RawType(const std::string& name, uint32_t max_size)
{
  setName(name.c_str());
  m_typeSize = max_size;
  m_isGetKeyDefined = false;
}

bool RawType::serialize(void* data, SerializedPayload_t* payload)
{
  const auto* s = static_cast<const RawSample*>(data);
  if (!s->bytes || s->size < 4 || s->size > payload->max_size) return false;
  std::memcpy(payload->data, s->bytes, s->size);
  payload->length = s->size;
  payload->encapsulation = s->bytes[1] == 1 ? CDR_LE : CDR_BE;
  return true;
}

bool RawType::deserialize(SerializedPayload_t* payload, void* data)
{
  auto* s = static_cast<RawSample*>(data);
  if (!s->sink || !payload->data) return false;
  s->sink->on_payload(payload->data, payload->length);
  return true;
}

std::function<uint32_t()> RawType::getSerializedSizeProvider(void* data)
{
  const uint32_t n = static_cast<const RawSample*>(data)->size;
  return [n] { return n; };
}

uint32_t max_serialized_size(const std::string& type_name)
{
  const auto* info = nao::reflect::find_type(type_name);
  if (!info) return 0;
  std::unique_ptr<fdds::TopicDataType> t(info->make_type());
  return t->m_typeSize;
}

struct RawParticipant::Reader : public fdds::DataReaderListener {
  std::string topic;
  RawSink* sink = nullptr;
  fdds::DataReader* reader = nullptr;
  RawSample sample;
  void on_data_available(fdds::DataReader* r) override
  {
    fdds::SampleInfo info;
    for (;;) {
      const auto rc = r->take_next_sample(&sample, &info);
      if (rc != ReturnCode_t::RETCODE_OK) break;
      sink->on_taken(info.valid_data, info);
    }
  }
};

RawParticipant::RawParticipant(fdds::DomainParticipant* like, const std::string& name, const std::string& partition)
{
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = like->get_qos();
  qos.name(name);
  participant_ = factory->create_participant(like->get_domain_id(), qos);
  if (!participant_) throw std::runtime_error("logger: could not create its raw DDS participant");
  fdds::PublisherQos pq = participant_->get_default_publisher_qos();
  pq.partition().push_back(partition.c_str());
  publisher_ = participant_->create_publisher(pq);
  fdds::SubscriberQos sq = participant_->get_default_subscriber_qos();
  sq.partition().push_back(partition.c_str());
  subscriber_ = participant_->create_subscriber(sq);
  if (!publisher_ || !subscriber_) throw std::runtime_error("logger: could not create a publisher/subscriber");
}

RawParticipant::~RawParticipant()
{
  close();
  if (participant_) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

void RawParticipant::close()
{
  for (auto& r : readers_) {
    if (r->reader) {
      r->reader->set_listener(nullptr);
      subscriber_->delete_datareader(r->reader);
      r->reader = nullptr;
    }
  }
  readers_.clear();
  for (auto* w : writers_) publisher_->delete_datawriter(w);
  writers_.clear();
}

fdds::Topic* RawParticipant::topic(const std::string& name, const std::string& type)
{
  for (auto& [n, t] : topics_) {
    if (n == name) return t;
  }
  if (!participant_->find_type(type).get()) {
    const uint32_t max = max_serialized_size(type);
    if (!max) throw std::runtime_error("logger: unknown type '" + type + "' for topic " + name);
    fdds::TypeSupport ts(new RawType(type, max));
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("logger: could not register raw type " + type);
    }
  }
  auto* t = participant_->create_topic(name, type, fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("logger: could not create topic " + name + " of type " + type);
  topics_.emplace_back(name, t);
  return t;
}

void RawParticipant::add_reader(const std::string& topic_name, const std::string& type, const std::string& profile,
                                RawSink& sink)
{
  auto* t = topic(topic_name, type);
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("logger: no data_reader profile '" + profile + "' in naostack.xml (topic " + topic_name +
                             ")");
  }
  auto r = std::make_unique<Reader>();
  r->topic = topic_name;
  r->sink = &sink;
  r->sample.sink = &sink;
  r->reader = subscriber_->create_datareader(t, qos, r.get(), fdds::StatusMask::data_available());
  if (!r->reader) throw std::runtime_error("logger: could not create a reader for " + topic_name);
  readers_.push_back(std::move(r));
}

fdds::DataWriter* RawParticipant::add_writer(const std::string& topic_name, const std::string& type,
                                             const std::string& profile)
{
  auto* t = topic(topic_name, type);
  fdds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("no data_writer profile '" + profile + "' in naostack.xml (topic " + topic_name + ")");
  }
  auto* w = publisher_->create_datawriter(t, qos);
  if (!w) throw std::runtime_error("could not create a writer for " + topic_name);
  writers_.push_back(w);
  return w;
}

bool RawParticipant::write(fdds::DataWriter* w, const uint8_t* bytes, uint32_t size)
{
  RawSample s;
  s.bytes = bytes;
  s.size = size;
  return w->write(&s);
}

int RawParticipant::matched_writers(const std::string& topic) const
{
  for (const auto& r : readers_) {
    if (r->topic == topic) {
      fdds::SubscriptionMatchedStatus st;
      r->reader->get_subscription_matched_status(st);
      return st.current_count;
    }
  }
  return -1;
}

}  // namespace naostack::logger
