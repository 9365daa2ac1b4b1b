# team_comm (issue 18): the SPL team message (wire format, receive statistics per teammate) and
# the message-budget planner, a library without DDS. The node around it is services/team_comm's
# node (written separately).
naostack_library(naostack_team_comm SOURCES message.cpp tracker.cpp budget.cpp params.cpp LIBS naostack_params)
