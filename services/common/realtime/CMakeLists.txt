# naostack_realtime: scheduling of the calling thread (SCHED_FIFO, SCHED_IDLE, CPU pinning).
naostack_library(naostack_realtime SOURCES realtime.cpp LIBS Threads::Threads)
