# The simulator: LoLA server (sim/lola), world and scenarios, renderer, sim process.
# each subfolder with a CMakeLists.txt adds itself.
file(GLOB common_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT common_dirs)
foreach(dir ${common_dirs})
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
