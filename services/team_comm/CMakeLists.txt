# team_comm (issue 18): the SPL team message (wire format, receive statistics per teammate) and
# the message-budget planner, a library without DDS. The node around it is services/team_comm's
# node (written separately).
naostack_library(naostack_team_comm SOURCES message.cpp tracker.cpp budget.cpp params.cpp LIBS naostack_params)
naostack_library(naostack_team_listener SOURCES listener.cpp LIBS naostack_team_comm naostack_gc_protocol)
naostack_library(naostack_team_comm_node
  SOURCES node.cpp
  LIBS naostack_team_comm naostack_gc_protocol naostack_runtime)
naostack_node(NAME team_comm CLASS naostack::team_comm::TeamCommNode
              HEADER services/team_comm/node.hpp LIBRARY naostack_team_comm_node)
