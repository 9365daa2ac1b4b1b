# GameController bridge: protocol library (no DDS) and the `gamecontroller` node.
naostack_library(naostack_gc_protocol SOURCES gc_protocol.cpp udp_socket.cpp)
naostack_library(naostack_gamecontroller SOURCES node.cpp LIBS naostack_gc_protocol naostack_runtime)
naostack_node(NAME gamecontroller CLASS naostack::gamecontroller::GameControllerNode
              HEADER services/gamecontroller/node.hpp LIBRARY naostack_gamecontroller)
