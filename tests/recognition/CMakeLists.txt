# The testing phase end to end: graphs/train.yaml on the demo, then
# graphs/test.yaml on its test phase and on another place's frames, and
# the answers to its annotation requests folded back (rir place fold).
if(NOT TARGET rir)
  return()
endif()
rir_test(recognition_test_phase_test SOURCES test_phase_test.cc
         DEPS rir_vision yaml-cpp LABELS integration)
add_dependencies(recognition_test_phase_test rir rir_plugin_sources
                 rir_plugin_sfm rir_plugin_annotation rir_plugin_evaluation
                 rir_plugin_core rir_plugin_sim rir_plugin_place
                 rir_plugin_background rir_plugin_objects
                 rir_plugin_recognition)
target_compile_definitions(recognition_test_phase_test PRIVATE
  RIR_BINARY="$<TARGET_FILE:rir>")

# A moved object's 6D pose and old place, at 640x480 on a ground-truth place.
rir_test(recognition_moved_object_test SOURCES moved_object_test.cc
         DEPS rir_vision yaml-cpp LABELS integration)
add_dependencies(recognition_moved_object_test rir rir_plugin_sources
                 rir_plugin_annotation rir_plugin_evaluation rir_plugin_core
                 rir_plugin_sim rir_plugin_place rir_plugin_background
                 rir_plugin_objects rir_plugin_recognition)
target_compile_definitions(recognition_moved_object_test PRIVATE
  RIR_BINARY="$<TARGET_FILE:rir>")

# The testing phase on the real APC and 7-Scenes samples (tools/real_data.sh).
rir_test(recognition_real_data_test SOURCES real_data_test.cc
         DEPS rir_vision LABELS integration)
add_dependencies(recognition_real_data_test rir rir_plugin_sources
                 rir_plugin_annotation rir_plugin_evaluation rir_plugin_core
                 rir_plugin_place rir_plugin_background rir_plugin_objects
                 rir_plugin_baselines rir_plugin_recognition)
target_compile_definitions(recognition_real_data_test PRIVATE
  RIR_BINARY="$<TARGET_FILE:rir>")
