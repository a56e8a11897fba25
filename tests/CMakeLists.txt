# Integration tests: whole graphs, plugin loading, the command line.
# Each subfolder with a CMakeLists.txt adds its own targets. The engine-only
# build (sanitizers) keeps just the folders that need no vision libraries.
set(rir_engine_test_dirs plugins)
file(GLOB rir_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT rir_test_dirs)
foreach(dir ${rir_test_dirs})
  get_filename_component(dir_name ${dir} NAME)
  if(RIR_ENGINE_ONLY AND NOT dir_name IN_LIST rir_engine_test_dirs)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
