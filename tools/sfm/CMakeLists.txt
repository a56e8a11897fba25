# Research executables of the SfM (plugins/sfm): evaluation against ground
# truth, option sweeps, memory measurement and the pose-graph replay. They
# link the algorithms (rir_sfm_core), not the plugin.

# Evaluation of an SfM result against a dataset's ground truth (ATE, RPE,
# per-camera extrinsic error): rir_eval_sfm DATASET RESULT_DIR.
add_executable(rir_eval_sfm eval_sfm_main.cc eval_pairs.cc)
target_link_libraries(rir_eval_sfm PRIVATE rir_vision)

# Option sweeps of RunPanoramicSfm on one dataset (keypoints extracted once):
# rir_sfm_sweep DATASET VARIANT... (how the README's choices were measured).
add_executable(rir_sfm_sweep sfm_sweep_main.cc)
target_link_libraries(rir_sfm_sweep PRIVATE rir_sfm_core)

# What the SfM holds per image, measured (plugins/sfm/pipeline/
# memory_accounting.h): rir_sfm_memory DATASET [MAX_FRAMES [CACHE_MB]]
# (plugins/sfm/MEASUREMENTS.md, Memory).
add_executable(rir_sfm_memory memory_main.cc)
target_link_libraries(rir_sfm_memory PRIVATE rir_sfm_core)

# Replay of the pose-graph stage (loop gate, final check) from a run's
# report.json: rir_sfm_pose_graph REPORT RIG OUT [KEY=VALUE...]
# (plugins/sfm/README.md).
add_executable(rir_sfm_pose_graph pose_graph_main.cc)
target_link_libraries(rir_sfm_pose_graph PRIVATE rir_sfm_core)
