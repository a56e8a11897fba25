# The place simulator: a static library (rir_sim_core) with the whole
# simulator, linked by the plugin module, the `rir sim` command and the tests.
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER sim_sources EXCLUDE REGEX "_(test|bench)\\.cc$")
list(FILTER sim_sources EXCLUDE REGEX "/plugin\\.cc$")
add_library(rir_sim_core STATIC ${sim_sources})
target_link_libraries(rir_sim_core PUBLIC rir_vision rir_runtime Eigen3::Eigen
                      ${OpenCV_LIBS} yaml-cpp Threads::Threads)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/plugin.cc)
  rir_plugin(sim SOURCES plugin.cc DEPS rir_sim_core)
endif()

# `rir sim` (tools/rir_sim.cc) needs the simulator library.
if(TARGET rir)
  target_link_libraries(rir PRIVATE rir_sim_core)
endif()

file(GLOB sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${sim_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  set(extra_sources "")
  if(test_name STREQUAL "test_changes_test")
    # Its cameras use the annotation tests' LookAt.
    set(extra_sources ${CMAKE_SOURCE_DIR}/plugins/annotation/test_scene.cc)
  endif()
  rir_test(sim_${test_name} SOURCES ${test_src} ${extra_sources}
    DEPS rir_sim_core LABELS sim)
endforeach()

file(GLOB sim_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(bench_src ${sim_benches})
  get_filename_component(bench_name ${bench_src} NAME_WE)
  rir_benchmark(sim_${bench_name} SOURCES ${bench_src} DEPS rir_sim_core)
endforeach()
