# One warning policy for every carenav target (DESIGN §6).
# CARENAV_WERROR turns warnings into errors; CI sets it.
option(CARENAV_WERROR "Treat warnings as errors" OFF)

add_library(carenav_warnings INTERFACE)
target_compile_options(carenav_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  # GCC 12 at -O3 reports false positives inside libstdc++'s inlined string and
  # vector code (GCC bugs 105329, 105651): keep these checks where they are sound.
  $<$<NOT:$<CONFIG:Release>>:-Wnull-dereference>
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<CONFIG:Release>>:-Wno-restrict>)
if(CARENAV_WERROR)
  target_compile_options(carenav_warnings INTERFACE -Werror)
endif()

# carenav_module(name SOURCES... DEPS...) — one library per module folder.
# The include root is the module's own include/ folder, so a header of a module
# that is not linked cannot be found: forbidden upward includes fail to build.
function(carenav_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(carenav_${name} STATIC ${M_SOURCES})
  add_library(carenav::${name} ALIAS carenav_${name})
  target_include_directories(carenav_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_compile_features(carenav_${name} PUBLIC cxx_std_20)
  target_link_libraries(carenav_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE carenav_warnings ${M_PRIVATE_DEPS})
endfunction()
