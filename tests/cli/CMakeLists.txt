# CLI tests: they run the built `rir` binary (path from $<TARGET_FILE:rir>)
# with the plugins of this build, and check exit codes, stdout/stderr and the
# files a command leaves.
if(NOT TARGET rir)
  return()
endif()

# The tests need the binary and every plugin built; ctest does not build.
get_property(cli_plugin_targets GLOBAL PROPERTY RIR_PLUGIN_TARGETS)

# What a scaffolded plugin needs to be built outside this tree with the same
# flags as the host (so the loader accepts its header): the compile
# definitions of the top-level directory and the runtime library.
get_directory_property(cli_host_defs DIRECTORY ${CMAKE_SOURCE_DIR}
                       COMPILE_DEFINITIONS)
set(cli_host_build "set(RIR_REPO [==[${CMAKE_SOURCE_DIR}]==])\n")
string(APPEND cli_host_build
       "set(RIR_RUNTIME_LIB [==[$<TARGET_FILE:rir_runtime>]==])\n")
string(APPEND cli_host_build "add_compile_definitions(\n")
foreach(def ${cli_host_defs})
  string(APPEND cli_host_build "  [==[${def}]==]\n")
endforeach()
string(APPEND cli_host_build ")\n")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/host_build.cmake
     CONTENT "${cli_host_build}")

foreach(test_name cli_commands_test cli_scaffold_test cli_validate_dataflow_test)
  rir_test(${test_name} SOURCES ${test_name}.cc cli_runner.cc
           DEPS rir_runtime LABELS cli)
  add_dependencies(${test_name} rir ${cli_plugin_targets})
  target_compile_definitions(${test_name} PRIVATE
    RIR_CLI_BINARY="$<TARGET_FILE:rir>"
    RIR_CLI_PLUGIN_DIR="${RIR_PLUGIN_OUTPUT_DIR}"
    RIR_CLI_HOST_BUILD="${CMAKE_CURRENT_BINARY_DIR}/host_build.cmake"
    RIR_CLI_SCAFFOLD_PROJECT="${CMAKE_CURRENT_SOURCE_DIR}/scaffold_project"
    RIR_CLI_CMAKE="${CMAKE_COMMAND}"
    RIR_CLI_CTEST="${CMAKE_CTEST_COMMAND}"
    RIR_CLI_MAKE_PROGRAM="${CMAKE_MAKE_PROGRAM}"
    RIR_CLI_GENERATOR="${CMAKE_GENERATOR}"
    RIR_CLI_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
endforeach()

# `rir info` / `rir convert` on the real samples; reads the results back
# through the vision layer to compare frames.
rir_test(cli_dataset_test SOURCES cli_dataset_test.cc cli_runner.cc
         DEPS rir_vision LABELS cli)
add_dependencies(cli_dataset_test rir)
target_compile_definitions(cli_dataset_test PRIVATE
  RIR_CLI_BINARY="$<TARGET_FILE:rir>"
  RIR_CLI_PLUGIN_DIR="${RIR_PLUGIN_OUTPUT_DIR}")

# `rir convert` on broken copies of a real sample: DST appears whole or not
# at all.
rir_test(cli_convert_atomic_test SOURCES cli_convert_atomic_test.cc
         cli_runner.cc DEPS rir_vision LABELS cli)
add_dependencies(cli_convert_atomic_test rir)
target_compile_definitions(cli_convert_atomic_test PRIVATE
  RIR_CLI_BINARY="$<TARGET_FILE:rir>"
  RIR_CLI_PLUGIN_DIR="${RIR_PLUGIN_OUTPUT_DIR}")

# The bad-input table (cli_bad_inputs_test.cc): broken graphs, datasets, rigs,
# places and bundles through the command line; writes a good sequence with
# OpenCV to break it.
rir_test(cli_bad_inputs_test SOURCES cli_bad_inputs_test.cc
         bad_input_cases.cc cli_runner.cc DEPS rir_vision LABELS cli)
add_dependencies(cli_bad_inputs_test rir ${cli_plugin_targets})
target_compile_definitions(cli_bad_inputs_test PRIVATE
  RIR_CLI_BINARY="$<TARGET_FILE:rir>"
  RIR_CLI_PLUGIN_DIR="${RIR_PLUGIN_OUTPUT_DIR}")
