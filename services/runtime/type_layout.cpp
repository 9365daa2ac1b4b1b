#include "services/runtime/type_layout.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>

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

  constexpr uint32_t kEncapsulation = 4;

  // Each sample is encoded, and its CDR bytes are read as the struct, as a zero-copy reader
  // does; that must give the sample back, member by member (padding, which no member owns and
  // the sample never initialised, plays no part). Two seeds, so no member matches by chance.
  c.same_bytes = true;
  for (uint32_t seed : {11u, 12u}) {
    std::unique_ptr<void, void (*)(void*)> sample(type.create(), type.destroy);
    type.fill(sample.get(), seed);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(t->getSerializedSizeProvider(sample.get())());
    if (!t->serialize(sample.get(), &payload) || payload.length < kEncapsulation) {
      c.same_bytes = false;
      return c;
    }
    c.cdr_bytes = payload.length - kEncapsulation;
    const size_t common = std::min<size_t>(c.cdr_bytes, type.size);
    // The CDR bytes in a zeroed, suitably aligned buffer, taken as the struct.
    std::unique_ptr<void, void (*)(void*)> as_struct(std::aligned_alloc(alignof(std::max_align_t),
                                                                        (type.size + 63) / 64 * 64),
                                                     std::free);
    if (!as_struct) {
      c.same_bytes = false;
      return c;
    }
    std::memset(as_struct.get(), 0, type.size);
    std::memcpy(as_struct.get(), payload.data + kEncapsulation, common);
    // The same length too: a struct with tail padding would be loaned a slot shorter than itself.
    if (c.cdr_bytes != type.size || !type.equal(as_struct.get(), sample.get())) {
      // Where: the first byte of CDR that differs from the sample's memory.
      const auto* memory = static_cast<const uint8_t*>(sample.get());
      c.first_difference = 0;
      while (c.first_difference < common &&
             memory[c.first_difference] == payload.data[kEncapsulation + c.first_difference])
        ++c.first_difference;
      c.same_bytes = false;
      return c;
    }
  }
  c.first_difference = c.cdr_bytes;
  // A loan hands out m_typeSize bytes: the encapsulation, then the struct. Shorter: not plain.
  if (t->m_typeSize < type.size + kEncapsulation) c.same_bytes = false;
  return c;
}

bool offered_as_plain(const nao::reflect::TypeInfo& type)
{
  static std::mutex mu;
  static std::map<const nao::reflect::TypeInfo*, bool> known;
  std::lock_guard lock(mu);
  const auto it = known.find(&type);
  if (it != known.end()) return it->second;
  return known[&type] = check_layout(type).plain();
}

}  // namespace naostack::runtime
