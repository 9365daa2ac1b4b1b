// Node::shutdown against handlers that are running (issue 20): a node whose handler publishes is
// shut down again and again while samples keep arriving and a handler is in the middle of its
// work. No handler may run on, or publish on an output, once shutdown has removed it: the abort
// seen at the end of the sim stack was a handler writing on a DataWriter already deleted.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "services/runtime/node.hpp"
#include "test/support/process.hpp"

using namespace naostack;
using namespace std::chrono_literals;

namespace {

// Relays every nao/odometry sample as a nao/field_boundary, slowly: shutdown comes while one is
// being relayed. The output is declared before the input, as most nodes do.
class Relay : public runtime::Node {
public:
  explicit Relay(runtime::NodeContext& ctx) : Node(ctx), out_(publish(topics::field_boundary))
  {
    subscribe(topics::odometry, [this](const nao::Odometry&) {
      running = true;
      std::this_thread::sleep_for(2ms);
      nao::FieldBoundary b;
      out_.publish(b);
      ++relayed;
      running = false;
    });
  }
  ~Relay() override { shutdown(); }
  std::atomic<bool> running{false};
  std::atomic<int> relayed{0};

private:
  runtime::Publication<nao::FieldBoundary>& out_;
};

}  // namespace

TEST(SpineShutdown, NoHandlerRunsOrPublishesOnceANodeIsShutDownWhileSamplesKeepComing)
{
  runtime::ParticipantOptions po;
  po.robot = "relay" + std::to_string(::getpid());
  runtime::Participant source_participant(po);
  runtime::Participant participant(po);
  runtime::TopicCounter counter;
  runtime::Publication<nao::Odometry> source(source_participant, topics::odometry, "", counter);
  std::atomic<bool> stop{false};
  std::thread feeder([&] {
    nao::Odometry o;
    while (!stop) {
      o.header().stamp_ns(0);
      source.publish(o);
      std::this_thread::sleep_for(500us);
    }
  });
  auto params = runtime::Params::from_string("", "test");
  int shut_mid_handler = 0;
  for (int i = 0; i < 40; ++i) {
    runtime::NodeContext ctx{participant, params, "relay", false};
    auto relay = std::make_unique<Relay>(ctx);
    ASSERT_TRUE(naostack::test::wait_until([&] { return relay->relayed >= 2; }, 5s))
        << "round " << i << ": nothing relayed";
    // In the middle of a handler, as the stop of a running stack finds one.
    while (!relay->running) std::this_thread::yield();
    shut_mid_handler++;
    relay->shutdown();
    EXPECT_FALSE(relay->running) << "round " << i << ": a handler still runs after shutdown()";
    const int after = relay->relayed;
    std::this_thread::sleep_for(5ms);
    EXPECT_EQ(relay->relayed, after) << "round " << i << ": a handler ran after shutdown()";
    relay.reset();
  }
  stop = true;
  feeder.join();
  std::cout << shut_mid_handler << " shutdowns in the middle of a handler\n";
}
