cmake_minimum_required(VERSION 3.20)
# C is enabled because PCL's CMake config pulls VTK, whose MPI target needs it.
project(rir VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

# Hidden visibility everywhere: plugins export only their two entry points.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(RIR_ENGINE_ONLY "Build only the engine runtime and its tests (sanitizer CI build)" OFF)
option(RIR_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)
option(RIR_BUILD_FUZZERS
  "Build only the parsers and their libFuzzer harnesses (fuzz/; clang)" OFF)

if(RIR_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RIR_BUILD_FUZZERS needs clang (libFuzzer): "
                        "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Everything built here carries coverage for libFuzzer and the sanitizers;
  # the harnesses add libFuzzer's main (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Where built plugin libraries go; the loader searches here after RIR_PLUGIN_PATH.
set(RIR_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/plugins)
set(RIR_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_PREFIX}/lib/rir/plugins)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(RirHelpers)

find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED COMPONENTS filesystem)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
if(RIR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

set(RIR_EIGEN_VERSION "none")
set(RIR_OPENCV_VERSION "none")
set(RIR_CERES_VERSION "none")
set(RIR_PCL_VERSION "none")
set(RIR_OCTOMAP_VERSION "none")
if(RIR_BUILD_FUZZERS)
  # The parsers need Eigen and OpenCV's core and imgproc only.
  find_package(Eigen3 REQUIRED NO_MODULE)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc)
elseif(NOT RIR_ENGINE_ONLY)
  find_package(Eigen3 REQUIRED NO_MODULE)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d flann)
  # Ceres: sfm plugin (required: a missing install must fail, not skip SfM).
  # BLAS: Debian's Ceres config names ATLAS' libf77blas and libatlas beside
  # libblas and liblapack, and CMake's FindBLAS (run by it for SuiteSparse)
  # prefers ATLAS too. Linked directly, libf77blas comes first in the symbol
  # lookup and its dgemm_ serves CHOLMOD whatever BLAS Debian's alternatives
  # select. Generic libblas/liblapack only, so that the BLAS is the
  # alternatives' choice (OpenBLAS, tools/setup.sh; the difference is
  # measured by plugins/sfm/pose_graph/pose_graph_bench.cc).
  set(BLA_VENDOR Generic)
  find_package(Ceres REQUIRED)
  get_target_property(_rir_ceres_libs Ceres::ceres INTERFACE_LINK_LIBRARIES)
  if(_rir_ceres_libs)
    list(FILTER _rir_ceres_libs EXCLUDE REGEX "/lib(f77blas|atlas)\\.so")
    set_target_properties(Ceres::ceres PROPERTIES
      INTERFACE_LINK_LIBRARIES "${_rir_ceres_libs}")
  endif()
  # OctoMap: the background model (engine/vision/place/background_model.h,
  # paper §5.1) is part of rir_vision, so it is required; recorded in the
  # plugin ABI header.
  find_package(octomap REQUIRED)
  set(RIR_EIGEN_VERSION "${Eigen3_VERSION}")
  set(RIR_OPENCV_VERSION "${OpenCV_VERSION}")
  set(RIR_CERES_VERSION "${Ceres_VERSION}")
  if(octomap_FOUND)
    set(RIR_OCTOMAP_VERSION "${octomap_VERSION}")
  endif()
endif()

# One set of compile definitions for the whole build: the plugin header
# records them and the loader refuses a plugin built with other versions.
add_compile_definitions(
  RIR_ENGINE_VERSION="${PROJECT_VERSION}"
  RIR_EIGEN_VERSION="${RIR_EIGEN_VERSION}"
  RIR_OPENCV_VERSION="${RIR_OPENCV_VERSION}"
  RIR_CERES_VERSION="${RIR_CERES_VERSION}"
  RIR_PCL_VERSION="${RIR_PCL_VERSION}"
  RIR_OCTOMAP_VERSION="${RIR_OCTOMAP_VERSION}"
  RIR_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  RIR_PLUGIN_BUILD_DIR="${RIR_PLUGIN_OUTPUT_DIR}"
  RIR_PLUGIN_INSTALL_DIR="${RIR_PLUGIN_INSTALL_DIR}"
  RIR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

enable_testing()
include_directories(${CMAKE_SOURCE_DIR})

add_subdirectory(engine/runtime)
if(RIR_BUILD_FUZZERS)
  # The harnesses build the parsers they need from their sources; nothing
  # else of the tree is configured.
  add_subdirectory(fuzz)
  return()
endif()
if(NOT RIR_ENGINE_ONLY)
  add_subdirectory(engine/vision)
  add_subdirectory(tools)
  # Every plugins/<domain>/ with a CMakeLists.txt is a plugin library.
  file(GLOB rir_plugin_dirs LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/plugins/*)
  list(SORT rir_plugin_dirs)
  foreach(dir ${rir_plugin_dirs})
    if(EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    endif()
  endforeach()
  # Research executables that link a plugin's algorithms (after the plugins).
  add_subdirectory(tools/sfm)
endif()

# Integration tests last, so they can refer to every target above.
add_subdirectory(tests)
