# topic_pub: publishes deterministic pattern samples (naostack-topic pub; wiring and type checks).
topics: [all]      # topic names of services/runtime/topics.hpp, or "all"
seed: 1            # pattern seed; topic_check must use the same
rate_hz: 10        # rounds per second, one sample per topic each round
count: 0           # rounds to publish; 0: until stopped
