# librir_background.so: the background model of a place (paper §5.1):
# the OctoMap of the unmovable structure and its label side table
# (engine/vision/place/background_model.h).
rir_plugin(background SOURCES
  plugin.cc
  build_background.cc
  DEPS rir_vision)

file(GLOB background_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${background_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(background_${test_name} SOURCES ${test_src} DEPS rir_vision
    LABELS plugins)
  add_dependencies(background_${test_name} rir_plugin_background)
endforeach()

# The goal measurements of the background model (see the file comment).
add_executable(background_measure background_measure.cc)
target_link_libraries(background_measure PRIVATE rir_vision)
set_target_properties(background_measure PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
