# Integration test of graphs/eval_propagation.yaml: runs the built `rir`
# binary on the real APC scene and checks the files and the metric.
if(NOT TARGET rir)
  return()
endif()
rir_test(annotation_eval_propagation_test SOURCES eval_propagation_test.cc
         DEPS rir_vision LABELS integration)
add_dependencies(annotation_eval_propagation_test rir rir_plugin_sources
                 rir_plugin_annotation rir_plugin_evaluation rir_plugin_core)
target_compile_definitions(annotation_eval_propagation_test PRIVATE
  RIR_ANNOT_BINARY="$<TARGET_FILE:rir>")

# The demo place through graphs/train.yaml, checked by a validator of place
# directories that uses no rir code (place_validator.h), and
# graphs/train_from_sfm.yaml on its sfm/ folder (same labels and metrics).
rir_test(annotation_place_directory_test
         SOURCES place_directory_test.cc place_validator.cc
         DEPS yaml-cpp ${OpenCV_LIBS} LABELS integration)
add_dependencies(annotation_place_directory_test rir rir_plugin_sources
                 rir_plugin_sfm rir_plugin_annotation rir_plugin_evaluation
                 rir_plugin_core rir_plugin_sim rir_plugin_place
                 rir_plugin_background rir_plugin_objects)
target_compile_definitions(annotation_place_directory_test PRIVATE
  RIR_ANNOT_BINARY="$<TARGET_FILE:rir>")

# graphs/train.yaml on the demo: frames SfM leaves unplaced are skipped, and
# a rerun into the same folder leaves exactly what place.yaml lists.
rir_test(annotation_train_rerun_test
         SOURCES train_rerun_test.cc place_validator.cc
         DEPS yaml-cpp ${OpenCV_LIBS} LABELS integration)
add_dependencies(annotation_train_rerun_test rir rir_plugin_sources
                 rir_plugin_sfm rir_plugin_annotation rir_plugin_evaluation
                 rir_plugin_core rir_plugin_sim)
target_compile_definitions(annotation_train_rerun_test PRIVATE
  RIR_ANNOT_BINARY="$<TARGET_FILE:rir>")
