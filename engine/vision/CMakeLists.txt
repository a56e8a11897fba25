# The shared vision library: payload types at the top, the rest in one
# sub-folder per concern (geometry, features, io, metrics, calibration,
# labels; README.md). Every .cc of the tree is part of it.
file(GLOB_RECURSE vision_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER vision_sources EXCLUDE REGEX "_(test|bench)\\.cc$")
rir_library(rir_vision SOURCES ${vision_sources}
  DEPS rir_runtime Eigen3::Eigen ${OpenCV_LIBS} yaml-cpp ${OCTOMAP_LIBRARIES})

file(GLOB_RECURSE vision_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${vision_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(vision_${test_name} SOURCES ${test_src} DEPS rir_vision LABELS vision)
endforeach()

file(GLOB_RECURSE vision_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(bench_src ${vision_benches})
  get_filename_component(bench_name ${bench_src} NAME_WE)
  rir_benchmark(${bench_name} SOURCES ${bench_src} DEPS rir_vision)
endforeach()
