// DDS endpoints that move CDR bytes without (de)serializing them: a TopicDataType registered
// under the real type name ("nao::SensorFrame"), so it matches every writer and reader of that
// type, whose deserialize() hands the received payload to a sink and whose serialize() copies
// given bytes. The logger never deserializes or re-serializes a sample; the replay tool
// publishes logged bytes as they were.
//
// A participant can have only one type registered per name, so these live on a participant of
// their own (RawParticipant), never on the one typed nodes share.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

namespace naostack::logger {

// Gets the bytes of each received sample, in the DDS receive thread. It must not block.
class RawSink {
public:
  virtual ~RawSink() = default;
  // The payload (4-byte encapsulation + CDR), valid only during the call.
  virtual void on_payload(const uint8_t* data, uint32_t size) = 0;
  // After the sample was taken: valid or not (data-sharing can find a sample overwritten after
  // reading it; then valid is false and what on_payload did must be undone).
  virtual void on_taken(bool valid, const eprosima::fastdds::dds::SampleInfo& info) = 0;
};

// What a raw sample is, for both directions.
struct RawSample {
  RawSink* sink = nullptr;         // reading
  const uint8_t* bytes = nullptr;  // writing: encapsulation + CDR
  uint32_t size = 0;
};

class RawType : public eprosima::fastdds::dds::TopicDataType {
public:
  // max_size: the real type's largest serialized size (payload buffers are this big).
  RawType(const std::string& name, uint32_t max_size);
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  // Bounded: data-sharing readers accept it (a reader of an unbounded type falls back to SHM).
  bool is_bounded() const override { return true; }
  bool is_plain() const override { return false; }
};

// The largest serialized size of a type of the IDL type table, 0 if unknown.
uint32_t max_serialized_size(const std::string& type_name);

// A participant with the same QoS as `like` (same transports, peers, domain), holding raw
// endpoints. Readers and writers get their QoS from the named profiles of naostack.xml.
class RawParticipant {
public:
  RawParticipant(eprosima::fastdds::dds::DomainParticipant* like, const std::string& name,
                 const std::string& partition);
  ~RawParticipant();
  RawParticipant(const RawParticipant&) = delete;
  RawParticipant& operator=(const RawParticipant&) = delete;

  // A reader whose samples go to sink. Throws std::runtime_error naming topic/type/profile.
  void add_reader(const std::string& topic, const std::string& type, const std::string& profile, RawSink& sink);
  // A writer; write(bytes) publishes them as a sample of the topic's type.
  eprosima::fastdds::dds::DataWriter* add_writer(const std::string& topic, const std::string& type,
                                                 const std::string& profile);
  static bool write(eprosima::fastdds::dds::DataWriter* w, const uint8_t* bytes, uint32_t size);
  // Number of writers matched to the reader of topic (tests, tools).
  int matched_writers(const std::string& topic) const;
  // Removes every endpoint (no sink is called after this returns).
  void close();

private:
  eprosima::fastdds::dds::Topic* topic(const std::string& name, const std::string& type);
  struct Reader;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::vector<std::unique_ptr<Reader>> readers_;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers_;
  std::vector<std::pair<std::string, eprosima::fastdds::dds::Topic*>> topics_;
};

}  // namespace naostack::logger
