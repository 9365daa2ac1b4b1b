// How a naostack topic is described to Foxglove, in one place for the MCAP export
// (naostack-log mcap) and the live / replay WebSocket bridge (monitor/foxglove): the schema is the
// whole IDL as "omgidl", named after the DDS type ("nao::SensorFrame"), and a message is the
// sample's CDR bytes as DDS sent them (encapsulation included) with the encoding "cdr".
#pragma once

#include <cstdint>
#include <string>

#include "services/logger/log_format.hpp"

namespace naostack::logtool {

inline constexpr const char* kMessageEncoding = "cdr";
inline constexpr const char* kSchemaEncoding = "omgidl";

struct TopicSchema {
  std::string name;      // the DDS type name, which the IDL defines
  std::string encoding;  // kSchemaEncoding
  std::string data;      // the IDL text
};

inline TopicSchema topic_schema(const std::string& type_name, const std::string& idl_text)
{
  return {type_name, kSchemaEncoding, idl_text};
}

// A record's time on the wall clock: the log's start plus its monotonic receive time since then.
inline uint64_t log_time_ns(const logger::FileHeader& h, uint64_t receive_ns)
{
  return h.start_wall_ns + (receive_ns - h.start_mono_ns);
}

}  // namespace naostack::logtool
