naostack_library(naostack_topic_nodes SOURCES topic_nodes.cpp LIBS naostack_runtime)
naostack_node(NAME topic_pub CLASS naostack::topic_tool::TopicPubNode HEADER tools/topic/topic_nodes.hpp
              LIBRARY naostack_topic_nodes)
naostack_node(NAME topic_check CLASS naostack::topic_tool::TopicCheckNode HEADER tools/topic/topic_nodes.hpp
              LIBRARY naostack_topic_nodes)
naostack_executable(naostack-topic SOURCES main.cpp LIBS naostack_topic_nodes)
