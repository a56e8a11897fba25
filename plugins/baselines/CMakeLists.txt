# librir_baselines.so: the paper's nearest-view baselines (Table 2).
rir_plugin(baselines SOURCES
  plugin.cc
  baselines_nodes.cc
  training_set.cc
  nearest_pose.cc
  warp_labels.cc
  DEPS rir_vision)

file(GLOB baselines_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${baselines_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(baselines_${test_name} SOURCES ${test_src}
    ${CMAKE_SOURCE_DIR}/plugins/annotation/test_scene.cc DEPS rir_vision
    LABELS plugins)
  add_dependencies(baselines_${test_name} rir_plugin_baselines)
endforeach()
