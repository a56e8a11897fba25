# librir_sources.so: dataset source nodes and writers (issue 3).
rir_plugin(sources SOURCES
  plugin.cc
  dataset_source.cc
  rig_sequence.cc
  tum_rgbd.cc
  frame_folder.cc
  apc.cc
  icl.cc
  auto.cc
  collect_sequence.cc
  write_rig_sequence.cc
  write_trajectory.cc
  write_point_cloud.cc
  DEPS rir_vision)

# Node tests: load librir_sources.so and run the nodes through NodeRunner.
file(GLOB sources_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${sources_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(sources_${test_name} SOURCES ${test_src} DEPS rir_vision
    LABELS plugins)
  add_dependencies(sources_${test_name} rir_plugin_sources)
endforeach()
