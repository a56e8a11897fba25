# One-line helpers to add a library, a plugin, a test and a benchmark.

# rir_library(NAME SOURCES a.cc b.cc DEPS lib1 lib2)
# A shared library of the project (e.g. rir_runtime, rir_vision).
function(rir_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} SHARED ${ARG_SOURCES})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  # Project libraries export everything they declare: their users are the
  # tools and plugins of this build, compiled with the same flags.
  set_target_properties(${name} PROPERTIES CXX_VISIBILITY_PRESET default
                                           VISIBILITY_INLINES_HIDDEN OFF)
endfunction()

# rir_plugin(DOMAIN SOURCES a.cc DEPS rir_vision)
# Builds plugins/<domain> as lib rir_<domain>.so into the plugin folder.
function(rir_plugin domain)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(target rir_plugin_${domain})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE rir_runtime ${ARG_DEPS})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME rir_${domain}
    LIBRARY_OUTPUT_DIRECTORY ${RIR_PLUGIN_OUTPUT_DIR})
  install(TARGETS ${target} LIBRARY DESTINATION lib/rir/plugins)
  set_property(GLOBAL APPEND PROPERTY RIR_PLUGIN_TARGETS ${target})
endfunction()

# rir_test(NAME SOURCES a_test.cc DEPS lib [LABELS l])
# A GoogleTest executable registered with CTest. Tests find the built
# plugins through RIR_PLUGIN_PATH and the real data through RIR_DATA_DIR.
function(rir_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main Threads::Threads)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "RIR_PLUGIN_PATH=${RIR_PLUGIN_OUTPUT_DIR};RIR_DATA_DIR=${CMAKE_SOURCE_DIR}/../shared/data/real;RIR_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    TIMEOUT 900)
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# rir_benchmark(NAME SOURCES a_bench.cc DEPS lib)
function(rir_benchmark name)
  if(NOT RIR_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark Threads::Threads)
endfunction()
