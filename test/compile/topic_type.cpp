// A wrong type on a typed topic is a compile error (issue 19). topics::sensors is a
// topics::Topic<nao::SensorFrame>; this node uses it with the type NAOSTACK_TOPIC_TYPE in the one
// way NAOSTACK_TOPIC_USE picks. test/compile/CMakeLists.txt builds it with nao::Odometry (must not
// compile) and with nao::SensorFrame (must compile: the control that the failure is the type, not
// a missing include or a broken runtime).
#include "services/runtime/node.hpp"

#ifndef NAOSTACK_TOPIC_TYPE
#error "NAOSTACK_TOPIC_TYPE: the type to use topics::sensors with"
#endif
#ifndef NAOSTACK_TOPIC_USE
#define NAOSTACK_TOPIC_USE 0  // every use
#endif

namespace naostack::compile_test {

using T = NAOSTACK_TOPIC_TYPE;

class TopicTypeNode : public runtime::Node {
public:
  explicit TopicTypeNode(runtime::NodeContext& ctx) : Node(ctx)
  {
#if NAOSTACK_TOPIC_USE == 0 || NAOSTACK_TOPIC_USE == 1
    // The type named explicitly.
    publish<T>(topics::sensors);
#endif
#if NAOSTACK_TOPIC_USE == 0 || NAOSTACK_TOPIC_USE == 2
    // The type taken from the topic, kept as a publication of another type.
    [[maybe_unused]] runtime::Publication<T>& pub = publish(topics::sensors);
#endif
#if NAOSTACK_TOPIC_USE == 0 || NAOSTACK_TOPIC_USE == 3
    // A handler for another type.
    subscribe(topics::sensors, [](const T&) {});
#endif
  }
};

}  // namespace naostack::compile_test
