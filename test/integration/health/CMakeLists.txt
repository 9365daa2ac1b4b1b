naostack_test(test_health_node SOURCES test_health_node.cpp LIBS naostack_runtime naostack_health_core naostack_test_support
  LABELS integration DOMAIN 140 TIMEOUT 90)
target_compile_definitions(test_health_node PRIVATE NAOSTACK_GIT_HASH="${NAOSTACK_GIT_HASH}")
add_dependencies(test_health_node naostack-node)
# nao/launcher_status (a fake launcher in the test) folded into team/health.
naostack_test(test_health_launcher SOURCES test_health_launcher.cpp LIBS naostack_runtime naostack_test_support
  LABELS integration DOMAIN 144 TIMEOUT 90)
add_dependencies(test_health_launcher naostack-node)

# With the simulator and hal_nao (their binaries, when the build has them).
if(TARGET naostack-lola-sim AND TARGET naostack-hal)
  naostack_test(test_health_sim SOURCES test_health_sim.cpp LIBS naostack_runtime naostack_test_support
    LABELS integration DOMAIN 143 TIMEOUT 90)
  add_dependencies(test_health_sim naostack-node naostack-lola-sim naostack-hal)
endif()
# The `camera` warning (issue 20): the simulator's render lag raises none; a driver losing frames
# and frozen images do.
naostack_test(test_health_camera SOURCES test_health_camera.cpp LIBS naostack_runtime naostack_test_support
  LABELS integration DOMAIN 145 TIMEOUT 120)
add_dependencies(test_health_camera naostack-node naostack-sim)
