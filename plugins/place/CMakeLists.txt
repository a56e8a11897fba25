# librir_place.so: the place model's keyframes and dense labelled cloud
# (shared code in engine/vision/place).
rir_plugin(place SOURCES
  plugin.cc
  select_keyframes.cc
  dense_cloud_node.cc
  DEPS rir_vision)

file(GLOB place_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${place_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(place_${test_name} SOURCES ${test_src}
    ${CMAKE_SOURCE_DIR}/plugins/annotation/test_scene.cc DEPS rir_vision
    LABELS plugins)
  add_dependencies(place_${test_name} rir_plugin_place)
endforeach()
