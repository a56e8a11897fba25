# plugins/recognition: the testing phase (paper §5). The algorithms live in
# a static library so that unit tests and the plugin link the same code.
add_library(rir_recognition_core STATIC
  pipeline/conservative_propagation.cc pipeline/guided_match.cc pipeline/label_frame.cc pipeline/localize.cc pipeline/planar_pose.cc
  pipeline/relocalize.cc pipeline/request_bundle.cc pipeline/test_place.cc
  pipeline/unexplained_regions.cc)
target_link_libraries(rir_recognition_core PUBLIC rir_vision)
set_target_properties(rir_recognition_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# librir_recognition.so
rir_plugin(recognition SOURCES
  plugin.cc features_node.cc localize_node.cc label_frames_node.cc propagate_node.cc
  write_test_run.cc
  DEPS rir_recognition_core)

rir_test(recognition_planar_pose_test SOURCES pipeline/planar_pose_test.cc
  DEPS rir_recognition_core LABELS recognition)
rir_test(recognition_conservative_propagation_test
  SOURCES pipeline/conservative_propagation_test.cc
  DEPS rir_recognition_core LABELS recognition)
rir_test(recognition_guided_match_test SOURCES pipeline/guided_match_test.cc
  DEPS rir_recognition_core LABELS recognition)
rir_test(recognition_label_frame_test SOURCES pipeline/label_frame_test.cc
  DEPS rir_recognition_core LABELS recognition)
rir_test(recognition_model_free_space_test
  SOURCES pipeline/model_free_space_test.cc
  DEPS rir_recognition_core LABELS recognition)
