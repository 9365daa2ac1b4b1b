# Negative-compile tests (issue 19: "a wrong type on a topic is a compile error"). topic_type.cpp
# uses topics::sensors (a Topic<nao::SensorFrame>) with the type a -D names. Each wrong_* target
# uses it with nao::Odometry in one way (explicit publish<T>, a Publication<T>& bound to
# publish(topic), a subscribe handler of T) and its test expects the build to FAIL; the right
# target is the same source with nao::SensorFrame and every use, and its test expects the build to
# succeed, so a wrong_* test cannot pass for another reason (a missing include, a broken runtime).
# The targets are EXCLUDE_FROM_ALL: only these tests build them, with the tree's own build tool.
set(_uses publish bind subscribe)
foreach(_variant right wrong_publish wrong_bind wrong_subscribe)
  set(_target naostack_compile_topic_${_variant})
  add_library(${_target} OBJECT EXCLUDE_FROM_ALL topic_type.cpp)
  target_link_libraries(${_target} PRIVATE naostack_runtime)
  if(_variant STREQUAL "right")
    target_compile_definitions(${_target} PRIVATE NAOSTACK_TOPIC_TYPE=nao::SensorFrame NAOSTACK_TOPIC_USE=0)
  else()
    string(REPLACE "wrong_" "" _use ${_variant})
    list(FIND _uses ${_use} _index)
    math(EXPR _index "${_index} + 1")
    target_compile_definitions(${_target} PRIVATE NAOSTACK_TOPIC_TYPE=nao::Odometry NAOSTACK_TOPIC_USE=${_index})
  endif()
  add_test(NAME compile_topic_type_${_variant}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${_target})
  # One build tool at a time in the build tree.
  set_tests_properties(compile_topic_type_${_variant} PROPERTIES LABELS unit TIMEOUT 300
                       RESOURCE_LOCK naostack_build_tree)
  if(NOT _variant STREQUAL "right")
    set_tests_properties(compile_topic_type_${_variant} PROPERTIES WILL_FAIL TRUE)
  endif()
endforeach()
