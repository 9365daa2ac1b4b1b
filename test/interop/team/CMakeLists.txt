# Issue 18: a team of robots in network namespaces (made by the test), a GameController simulator
# on a sped-up 20-minute game, the monitor in game mode. Needs root.
naostack_test(interop_team_game_test SOURCES team_game_test.cpp LIBS naostack_test_support
              LABELS interop DOMAIN 210 TIMEOUT 600)
add_dependencies(interop_team_game_test naostack-node naostack-topic naostack-monitor naostack-gc-sim)
