# Whole-graph test of graphs/train_sfm_sim.yaml: the built `rir` runs it on
# the demo place rendered on the fly, the built `rir_eval_sfm` scores the
# result against the truth folder the graph wrote. ctest does not build, so
# the test depends on the binaries and the plugins the graph loads.
if(NOT TARGET rir OR NOT TARGET rir_eval_sfm OR NOT TARGET rir_plugin_sim
   OR NOT TARGET rir_plugin_sfm)
  return()
endif()

rir_test(sfm_sim_graph_test
         SOURCES sfm_sim_graph_test.cc ${CMAKE_SOURCE_DIR}/tests/cli/cli_runner.cc
         DEPS rir_vision LABELS sfm)
add_dependencies(sfm_sim_graph_test rir rir_eval_sfm rir_plugin_sim
                 rir_plugin_sfm)
target_include_directories(sfm_sim_graph_test PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(sfm_sim_graph_test PRIVATE
  RIR_CLI_BINARY="$<TARGET_FILE:rir>"
  RIR_CLI_PLUGIN_DIR="${RIR_PLUGIN_OUTPUT_DIR}"
  RIR_EVAL_SFM_BINARY="$<TARGET_FILE:rir_eval_sfm>"
  RIR_GRAPH_DIR="${CMAKE_SOURCE_DIR}/graphs")
