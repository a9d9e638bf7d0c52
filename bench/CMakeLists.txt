# carenav_bench(<name> SOURCES <files> LIBS <targets>) — one Google Benchmark program.
function(carenav_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark carenav_warnings)
  target_compile_definitions(${name} PRIVATE CARENAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

foreach(dir rt sim estimation planning controller can laser log tracking eval)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
