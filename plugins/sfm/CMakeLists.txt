# plugins/sfm: panoramic RGB-D structure from motion (issue 5, paper §4.3).
# The algorithms live in a static library (rir_sfm_core) so that unit tests,
# benchmarks and the plugin module link the same code; Ceres stays private
# to its .cc files.
add_library(rir_sfm_core STATIC
  bundle_adjustment.cc depth_check.cc keypoints.cc loop_search.cc
  memory_accounting.cc pair_checks.cc panoramic_sfm.cc pose_graph.cc pose_graph_init.cc
  sfm_adjust.cc sfm_initialise.cc sfm_report.cc vocabulary.cc)
target_link_libraries(rir_sfm_core PUBLIC rir_vision PRIVATE Ceres::ceres)

# Synthetic scenes with known ground truth, for tests and benchmarks only.
add_library(rir_sfm_testing STATIC testing/synthetic_scene.cc)
target_link_libraries(rir_sfm_testing PUBLIC rir_sfm_core)

foreach(test_name bundle_adjustment_test depth_check_test pair_checks_test
    rig_check_test panoramic_sfm_test pose_graph_test pose_graph_init_test)
  rir_test(sfm_${test_name} SOURCES ${test_name}.cc
    DEPS rir_sfm_core rir_sfm_testing LABELS sfm)
endforeach()

# librir_sfm.so: the nodes (sfm/Keypoints, sfm/PanoramicSfm, sfm/WriteSfm).
rir_plugin(sfm SOURCES
  plugin.cc keypoints_node.cc panoramic_sfm_node.cc write_sfm_node.cc
  DEPS rir_sfm_core)

# Evaluation of an SfM result against a dataset's ground truth (ATE, RPE,
# per-camera extrinsic error): rir_eval_sfm DATASET RESULT_DIR.
add_executable(rir_eval_sfm eval_sfm_main.cc eval_pairs.cc)
target_link_libraries(rir_eval_sfm PRIVATE rir_vision)

# Node tests load librir_sfm.so through the plugin loader; one runs
# graphs/sfm_handheld.yaml with the sources plugin.
rir_test(sfm_nodes_test SOURCES nodes_test.cc DEPS rir_vision LABELS plugins)
add_dependencies(sfm_nodes_test rir_plugin_sfm rir_plugin_sources)

# Option sweeps of RunPanoramicSfm on one dataset (keypoints extracted once):
# rir_sfm_sweep DATASET VARIANT... (how the README's choices were measured).
add_executable(rir_sfm_sweep sfm_sweep_main.cc)
target_link_libraries(rir_sfm_sweep PRIVATE rir_sfm_core)

# Keypoints spilled to a file with a bounded cache (feature_store.h), for
# sequences whose keypoints do not fit in memory; and the vocabulary test.
target_sources(rir_sfm_core PRIVATE feature_store.cc)
foreach(test_name feature_store_test loop_search_test vocabulary_test)
  rir_test(sfm_${test_name} SOURCES ${test_name}.cc DEPS rir_sfm_core
    LABELS sfm)
endforeach()

# Loop candidate scoring at tea-area scale against the session-4 scorer.
rir_benchmark(sfm_loop_search_bench SOURCES loop_search_bench.cc
  DEPS rir_sfm_core)

# The planar pose graph at tea-area scale on a synthetic tour (and the BLAS
# it runs on: pose_graph_bench.cc).
rir_benchmark(sfm_pose_graph_bench SOURCES pose_graph_bench.cc
  DEPS rir_sfm_core)

# What the SfM holds per image, measured (memory_accounting.h):
# rir_sfm_memory DATASET [MAX_FRAMES [CACHE_MB]] (MEASUREMENTS.md, Memory).
add_executable(rir_sfm_memory memory_main.cc)
target_link_libraries(rir_sfm_memory PRIVATE rir_sfm_core)
foreach(test_name memory_accounting_test spill_test)
  rir_test(sfm_${test_name} SOURCES ${test_name}.cc DEPS rir_sfm_core
    LABELS sfm)
endforeach()

# Replay of the pose-graph stage (loop gate, final check) from a run's
# report.json: rir_sfm_pose_graph REPORT RIG OUT [KEY=VALUE...] (README).
add_executable(rir_sfm_pose_graph pose_graph_main.cc)
target_link_libraries(rir_sfm_pose_graph PRIVATE rir_sfm_core)
