# Builds plugins scaffolded by `rir new-plugin` against an existing rir build,
# exactly as plugins/<domain>/ is built inside the tree: same helpers
# (cmake/RirHelpers.cmake), same compile definitions, the host's
# librir_runtime.so. Used by tests/cli/cli_scaffold_test.cc.
#   -DHOST_BUILD=<build>/tests/cli/host_build.cmake  (RIR_REPO, RIR_RUNTIME_LIB,
#                                                    the host's definitions)
#   -DSCAFFOLD_ROOT=<dir holding plugins/<domain>/>
cmake_minimum_required(VERSION 3.20)
project(rir_scaffold_check C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(${HOST_BUILD})
set(RIR_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/plugins)
include(${RIR_REPO}/cmake/RirHelpers.cmake)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

add_library(rir_runtime SHARED IMPORTED)
set_target_properties(rir_runtime PROPERTIES
  IMPORTED_LOCATION ${RIR_RUNTIME_LIB}
  INTERFACE_INCLUDE_DIRECTORIES ${RIR_REPO})
# The scaffold includes "plugins/<domain>/<domain>_nodes.h".
include_directories(${SCAFFOLD_ROOT})

enable_testing()
file(GLOB plugin_dirs LIST_DIRECTORIES true ${SCAFFOLD_ROOT}/plugins/*)
foreach(dir ${plugin_dirs})
  if(EXISTS ${dir}/CMakeLists.txt)
    get_filename_component(domain ${dir} NAME)
    add_subdirectory(${dir} ${CMAKE_BINARY_DIR}/plugin_${domain})
  endif()
endforeach()
