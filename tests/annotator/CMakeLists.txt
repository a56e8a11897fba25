# The annotator (rir annotate): bundle export and HTTP server tests in C++,
# and the end-to-end test in headless Chromium (run_browser_test.sh).
if(NOT TARGET rir_annotate)
  message(STATUS "tests/annotator: rir_annotate not built (needs cpp-httplib), skipped")
  return()
endif()

add_library(rir_annotator_test_data STATIC annotator_test_data.cc)
target_link_libraries(rir_annotator_test_data PUBLIC rir_vision)

rir_test(annotate_bundle_test SOURCES annotate_bundle_test.cc
         DEPS rir_annotate rir_annotator_test_data)
foreach(t annotate_server_test annotate_server_paths_test
          annotate_server_body_test annotate_server_origin_test)
  rir_test(${t} SOURCES ${t}.cc annotate_server_fixture.cc
           DEPS rir_annotate rir_annotator_test_data)
endforeach()

add_executable(annotator_make_sequence annotator_make_sequence.cc)
target_link_libraries(annotator_make_sequence PRIVATE rir_annotator_test_data)

if(TARGET rir)
  add_test(NAME annotator_browser
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_browser_test.sh
                   $<TARGET_FILE:rir> $<TARGET_FILE:annotator_make_sequence>
                   ${CMAKE_CURRENT_BINARY_DIR}/browser_work
                   ${CMAKE_CURRENT_BINARY_DIR}/annotator_screenshot.png)
  set_tests_properties(annotator_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                       LABELS browser)
endif()

rir_benchmark(annotate_server_bench SOURCES annotate_server_bench.cc
              DEPS rir_annotate rir_annotator_test_data)
