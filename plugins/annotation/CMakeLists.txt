# librir_annotation.so: the collective annotation stage of the paper (§4.4).
rir_plugin(annotation SOURCES
  plugin.cc
  select_views.cc
  top_view.cc
  simulated_annotator.cc
  associate_instances.cc
  association_truth.cc
  propagate_labels.cc
  write_results.cc
  place_manifest_node.cc
  read_sfm.cc
  read_place.cc
  DEPS rir_vision)

# Tests: the node tests load librir_annotation.so through NodeRunner;
# label_lookup_test calls the lookup directly (engine/vision/labels).
file(GLOB annotation_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${annotation_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(annotation_${test_name} SOURCES ${test_src} test_scene.cc
    DEPS rir_vision LABELS plugins)
  add_dependencies(annotation_${test_name} rir_plugin_annotation)
endforeach()

# Label transfer (lookup vs. splat) and stage cost on the real APC scene (see
# the file comment for the command).
rir_benchmark(annotation_bench SOURCES annotation_bench.cc
  label_transfer_scenes.cc test_scene.cc DEPS rir_vision)
if(TARGET annotation_bench)
  add_dependencies(annotation_bench rir_plugin_annotation)
  # test_scene.cc also holds the node tests' gtest fixture.
  target_link_libraries(annotation_bench PRIVATE GTest::gtest)
endif()

# The skipping of unplaced frames is checked through the label metric too
# (the evaluation plugin's target is defined later; CMake resolves it then).
if(TARGET annotation_unplaced_frames_test)
  add_dependencies(annotation_unplaced_frames_test rir_plugin_evaluation)
endif()
