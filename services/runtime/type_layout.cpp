#include "services/runtime/type_layout.hpp"

#include <memory>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "nao_reflect.hpp"

namespace naostack::runtime {

LayoutCheck check_layout(const nao::reflect::TypeInfo& type)
{
  LayoutCheck c;
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> t(type.make_type());
  c.generated_plain = t->is_plain();
  if (!c.generated_plain) return c;  // not shared as bytes: nothing to check

  // Two seeds, so that no field can match its padding by chance in both.
  c.same_bytes = true;
  for (uint32_t seed : {11u, 12u}) {
    std::unique_ptr<void, void (*)(void*)> sample(type.create(), type.destroy);
    type.fill(sample.get(), seed);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(t->getSerializedSizeProvider(sample.get())());
    constexpr uint32_t kEncapsulation = 4;
    if (!t->serialize(sample.get(), &payload) || payload.length < kEncapsulation) {
      c.same_bytes = false;
      return c;
    }
    // A plain type has only fixed-size members, so its CDR is never longer than the struct.
    c.cdr_bytes = payload.length - kEncapsulation;
    const auto* memory = static_cast<const uint8_t*>(sample.get());
    c.first_difference = c.cdr_bytes;
    for (uint32_t i = 0; i < c.cdr_bytes; ++i) {
      if (payload.data[kEncapsulation + i] != memory[i]) {
        c.first_difference = i;
        c.same_bytes = false;
        return c;
      }
    }
  }
  return c;
}

}  // namespace naostack::runtime
