# team_comm node over DDS and UDP on 127.0.0.1 (issue 18).
naostack_test(test_team_comm_node SOURCES test_team_comm_node.cpp LIBS naostack_team_comm_node naostack_identity_node
              LABELS integration DOMAIN 212 TIMEOUT 60)
