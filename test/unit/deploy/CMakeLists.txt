naostack_test(test_deploy
  SOURCES test_stack.cpp test_supervisor.cpp test_preflight.cpp test_robot_deploy.cpp test_replace.cpp
  LIBS naostack_deploy LABELS unit TIMEOUT 60)
