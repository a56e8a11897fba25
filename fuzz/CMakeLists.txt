# libFuzzer harnesses of the parsers (README.md). Configured only with
# -DRIR_BUILD_FUZZERS=ON (clang), which instruments the whole build; build
# them with `cmake --build BUILD --target rir_fuzzers`.

# The parsers, compiled from their sources: only what the harnesses reach,
# so that the instrumented build stays small.
add_library(rir_fuzz_parsers STATIC
  ${CMAKE_SOURCE_DIR}/engine/vision/io/instance_io.cc
  ${CMAKE_SOURCE_DIR}/engine/vision/io/labelme.cc
  ${CMAKE_SOURCE_DIR}/engine/vision/io/rig_io.cc
  ${CMAKE_SOURCE_DIR}/engine/vision/io/trajectory_io.cc
  ${CMAKE_SOURCE_DIR}/engine/vision/types.cc
  ${CMAKE_SOURCE_DIR}/plugins/sim/catalogue.cc
  ${CMAKE_SOURCE_DIR}/plugins/sim/place.cc
  ${CMAKE_SOURCE_DIR}/plugins/sim/place_files.cc
  ${CMAKE_SOURCE_DIR}/plugins/sim/place_gen.cc
  ${CMAKE_SOURCE_DIR}/plugins/sim/place_validate.cc
  ${CMAKE_SOURCE_DIR}/plugins/sim/scene_layout.cc
  ${CMAKE_SOURCE_DIR}/plugins/sim/scene_lights.cc)
target_include_directories(rir_fuzz_parsers PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rir_fuzz_parsers PUBLIC rir_runtime Eigen3::Eigen
                      opencv_core opencv_imgproc yaml-cpp)

set(rir_fuzz_harnesses graph labelme place rig frames trajectory)
foreach(harness ${rir_fuzz_harnesses})
  add_executable(fuzz_${harness} ${harness}_fuzz.cc)
  target_link_libraries(fuzz_${harness} PRIVATE rir_fuzz_parsers)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  list(APPEND rir_fuzz_targets fuzz_${harness})
endforeach()
add_custom_target(rir_fuzzers DEPENDS ${rir_fuzz_targets})
