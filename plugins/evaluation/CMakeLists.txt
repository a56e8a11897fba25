# librir_evaluation.so: the paper's metrics (§7) as graph nodes.
rir_plugin(evaluation SOURCES
  plugin.cc
  label_metrics_node.cc
  DEPS rir_vision)

file(GLOB evaluation_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${evaluation_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(evaluation_${test_name} SOURCES ${test_src} DEPS rir_vision
    LABELS plugins)
  add_dependencies(evaluation_${test_name} rir_plugin_evaluation)
endforeach()
