# identity (issue 18): the robot's one team and player number, its check and the file a run-time
# number is kept in (no DDS), and the node that publishes it on nao/identity.
naostack_library(naostack_identity
  SOURCES identity.cpp
  LIBS naostack_params)
naostack_library(naostack_identity_node
  SOURCES node.cpp
  LIBS naostack_identity naostack_runtime)
naostack_node(NAME identity CLASS naostack::identity::IdentityNode
              HEADER services/identity/node.hpp LIBRARY naostack_identity_node)
