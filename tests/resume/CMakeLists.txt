# graphs/train.yaml on a small simulated place, killed with SIGKILL during
# SfM, after SfM and during propagation, resumed with --resume each time:
# the outputs are byte-identical to an uninterrupted run's.
if(NOT TARGET rir)
  return()
endif()
rir_test(resume_kill_test SOURCES resume_kill_test.cc LABELS integration)
add_dependencies(resume_kill_test rir rir_plugin_sources rir_plugin_sfm
                 rir_plugin_annotation rir_plugin_evaluation rir_plugin_core
                 rir_plugin_sim)
target_compile_definitions(resume_kill_test PRIVATE
  RIR_BINARY="$<TARGET_FILE:rir>" RIR_GRAPHS="${CMAKE_SOURCE_DIR}/graphs")
