# librir_objects.so: the object library of a place (paper §5.2).
rir_plugin(objects SOURCES
  plugin.cc
  build_library.cc
  DEPS rir_vision)

# Measures the library on a rig sequence with ground truth (README).
add_executable(measure_object_library measure_object_library.cc)
target_link_libraries(measure_object_library PRIVATE rir_vision)

file(GLOB objects_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${objects_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(objects_${test_name} SOURCES ${test_src}
    ${CMAKE_SOURCE_DIR}/plugins/annotation/test_scene.cc DEPS rir_vision
    LABELS plugins)
  add_dependencies(objects_${test_name} rir_plugin_objects)
endforeach()
