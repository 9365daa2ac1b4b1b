# naostack-gc-sim: a GameController stand-in (a game on a sped-up clock, the team-message budget
# and rule checks) for tests and the sim; no DDS.
naostack_library(naostack_gc_sim SOURCES game.cpp LIBS naostack_gc_protocol naostack_team_comm)
naostack_executable(naostack-gc-sim SOURCES main.cpp LIBS naostack_gc_sim)
