# plugins/sfm: panoramic RGB-D structure from motion (issue 5, paper §4.3).
# The algorithms live in a static library (rir_sfm_core) so that unit tests,
# benchmarks and the plugin module link the same code; Ceres stays private
# to its .cc files.
add_library(rir_sfm_core STATIC
  pipeline/bundle_adjustment.cc pipeline/keypoints.cc
  pipeline/memory_accounting.cc pipeline/pair_checks.cc pipeline/panoramic_sfm.cc
  pose_graph/pose_graph.cc pose_graph/pose_graph_init.cc
  pipeline/sfm_adjust.cc pipeline/sfm_initialise.cc pipeline/sfm_report.cc)
target_link_libraries(rir_sfm_core PUBLIC rir_vision PRIVATE Ceres::ceres)

# Synthetic scenes with known ground truth, for tests and benchmarks only.
add_library(rir_sfm_testing STATIC testing/synthetic_scene.cc)
target_link_libraries(rir_sfm_testing PUBLIC rir_sfm_core)

foreach(test_src pipeline/bundle_adjustment_test pipeline/pair_checks_test
    pipeline/rig_check_test pipeline/panoramic_sfm_test pose_graph/pose_graph_test
    pose_graph/pose_graph_init_test)
  get_filename_component(test_name ${test_src} NAME)
  rir_test(sfm_${test_name} SOURCES ${test_src}.cc
    DEPS rir_sfm_core rir_sfm_testing LABELS sfm)
endforeach()

# librir_sfm.so: the nodes (sfm/Keypoints, sfm/PanoramicSfm, sfm/WriteSfm).
rir_plugin(sfm SOURCES
  plugin.cc keypoints_node.cc panoramic_sfm_node.cc write_sfm_node.cc
  DEPS rir_sfm_core)

# Node tests load librir_sfm.so through the plugin loader; one runs
# graphs/sfm_handheld.yaml with the sources plugin.
rir_test(sfm_nodes_test SOURCES nodes_test.cc DEPS rir_vision LABELS plugins)
add_dependencies(sfm_nodes_test rir_plugin_sfm rir_plugin_sources)

# The planar pose graph at tea-area scale on a synthetic tour (and the BLAS
# it runs on: pose_graph/pose_graph_bench.cc).
rir_benchmark(sfm_pose_graph_bench SOURCES pose_graph/pose_graph_bench.cc
  DEPS rir_sfm_core)

# What the SfM holds per image, measured (pipeline/memory_accounting.h; the
# tool is tools/sfm/memory_main.cc).
foreach(test_name memory_accounting_test spill_test)
  rir_test(sfm_${test_name} SOURCES pipeline/${test_name}.cc DEPS rir_sfm_core
    LABELS sfm)
endforeach()
