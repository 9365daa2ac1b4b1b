# The LoLA simulator: library (embedded by naostack-sim) and the standalone naostack-lola-sim.
naostack_library(naostack_lola_sim
  SOURCES lola_simulator.cpp lola_frames.cpp
  LIBS msgpackc-cxx naostack_realtime Threads::Threads)
naostack_executable(naostack-lola-sim
  SOURCES main.cpp
  LIBS naostack_lola_sim naostack_runtime)
