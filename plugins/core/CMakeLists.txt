# librir_core.so: generic nodes (ticks, stride, packet counts, text output)
# so graphs can be built and benchmarked without any vision plugin.
rir_plugin(core SOURCES
  plugin.cc
  ticks.cc
  stride.cc
  count_packets.cc
  write_text.cc)

# Node tests: each *_test.cc loads librir_core.so and runs nodes through
# NodeRunner.
file(GLOB core_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${core_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(core_${test_name} SOURCES ${test_src} DEPS rir_runtime
    LABELS plugins)
  add_dependencies(core_${test_name} rir_plugin_core)
endforeach()

# Scheduler overhead per tick on a core-only pipeline.
rir_benchmark(core_graph_bench SOURCES core_graph_bench.cc DEPS rir_runtime)
if(TARGET core_graph_bench)
  add_dependencies(core_graph_bench rir_plugin_core)
endif()
