// A sample's CDR bytes (encapsulation included) into its generated type, by DDS type name, for
// tools that hold raw samples (naostack-log, the Foxglove bridge).
#pragma once

#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "nao_reflect.hpp"

namespace naostack::logtool {

// False for an unknown type or malformed CDR (the generated deserializer throws on some).
template <class T> bool decode_cdr(const std::string& type, const uint8_t* cdr, uint32_t size, T& out)
{
  const auto* info = nao::reflect::find_type(type);
  if (!info) return false;
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> ts(info->make_type());
  eprosima::fastrtps::rtps::SerializedPayload_t p(size);
  std::memcpy(p.data, cdr, size);
  p.length = size;
  try {
    return ts->deserialize(&p, &out);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace naostack::logtool
