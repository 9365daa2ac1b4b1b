# Topic types: generated at build time, never committed.
#  - fastddsgen: C++ types and TopicDataTypes for Fast DDS (naostack_idl)
#  - idlgen.py:  reflection (JSON printing, pattern fill, type table) for tools and tests
#  - idlc:       C types for the Cyclone DDS interop tests (naostack_idl_cyclone)
set(IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/nao.idl)
set(GEN_DIR ${CMAKE_BINARY_DIR}/generated/idl)
file(MAKE_DIRECTORY ${GEN_DIR})

set(FASTDDS_OUT ${GEN_DIR}/nao.h ${GEN_DIR}/nao.cxx ${GEN_DIR}/naoPubSubTypes.h ${GEN_DIR}/naoPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${FASTDDS_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR} ${IDL_FILE} > ${GEN_DIR}/fastddsgen.log
  DEPENDS ${IDL_FILE}
  COMMENT "fastddsgen nao.idl")

# idlgen.py and its modules beside it.
set(IDLGEN ${CMAKE_CURRENT_SOURCE_DIR}/idlgen.py)
set(IDLGEN_SOURCES ${IDLGEN} ${CMAKE_CURRENT_SOURCE_DIR}/idlgen_parse.py ${CMAKE_CURRENT_SOURCE_DIR}/idlgen_cpp.py
    ${CMAKE_CURRENT_SOURCE_DIR}/idlgen_c.py)
set(REFLECT_OUT ${GEN_DIR}/nao_reflect.hpp ${GEN_DIR}/nao_reflect.cpp)
add_custom_command(
  OUTPUT ${REFLECT_OUT}
  COMMAND ${Python3_EXECUTABLE} ${IDLGEN} ${IDL_FILE} ${GEN_DIR}
  DEPENDS ${IDL_FILE} ${IDLGEN_SOURCES}
  COMMENT "idlgen nao.idl")

add_library(naostack_idl STATIC ${FASTDDS_OUT} ${REFLECT_OUT})
target_include_directories(naostack_idl PUBLIC ${GEN_DIR})
target_link_libraries(naostack_idl PUBLIC fastrtps fastcdr)
set_target_properties(naostack_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated code is not ours to warn about.
target_compile_options(naostack_idl PRIVATE -w)

if(NAOSTACK_INTEROP)
  find_program(IDLC idlc REQUIRED)
  # In a folder of its own (include as "cyclone/nao.h"): fastddsgen's C++ header is nao.h too.
  set(CYC_DIR ${CMAKE_BINARY_DIR}/generated/idl_cyclone/cyclone)
  file(MAKE_DIRECTORY ${CYC_DIR})
  add_custom_command(
    OUTPUT ${CYC_DIR}/nao.c ${CYC_DIR}/nao.h
    COMMAND ${IDLC} -o ${CYC_DIR} ${IDL_FILE}
    DEPENDS ${IDL_FILE}
    COMMENT "idlc nao.idl")
  add_custom_command(
    OUTPUT ${CYC_DIR}/nao_reflect_c.h ${CYC_DIR}/nao_reflect_c.c
    COMMAND ${Python3_EXECUTABLE} ${IDLGEN} ${IDL_FILE} ${CYC_DIR} --c
    DEPENDS ${IDL_FILE} ${IDLGEN_SOURCES}
    COMMENT "idlgen nao.idl (C)")
  add_library(naostack_idl_cyclone STATIC ${CYC_DIR}/nao.c ${CYC_DIR}/nao_reflect_c.c)
  target_include_directories(naostack_idl_cyclone PUBLIC ${CMAKE_BINARY_DIR}/generated/idl_cyclone)
  target_include_directories(naostack_idl_cyclone PRIVATE ${CYC_DIR})
  target_link_libraries(naostack_idl_cyclone PUBLIC CycloneDDS::ddsc)
  target_compile_options(naostack_idl_cyclone PRIVATE -w)
endif()
