# The graph runtime. Sources are every *.cc here except tests and benchmarks;
# every *_test.cc is its own test executable, every *_bench.cc a benchmark.
file(GLOB runtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER runtime_sources EXCLUDE REGEX "_(test|bench)\\.cc$")
# OpenSSL: SHA-256 of the run cache's keys and entries (run_cache.h).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
rir_library(rir_runtime SOURCES ${runtime_sources}
  DEPS yaml-cpp Boost::filesystem Threads::Threads OpenSSL::Crypto
  ${CMAKE_DL_LIBS})
target_include_directories(rir_runtime PUBLIC ${CMAKE_SOURCE_DIR})

file(GLOB runtime_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(test_src ${runtime_tests})
  get_filename_component(test_name ${test_src} NAME_WE)
  rir_test(runtime_${test_name} SOURCES ${test_src} DEPS rir_runtime LABELS engine)
endforeach()

file(GLOB runtime_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(bench_src ${runtime_benches})
  get_filename_component(bench_name ${bench_src} NAME_WE)
  rir_benchmark(${bench_name} SOURCES ${bench_src} DEPS rir_runtime)
endforeach()
