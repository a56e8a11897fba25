# Integration tests: whole graphs, plugin loading, the command line.
# Each subfolder with a CMakeLists.txt adds its own targets.
file(GLOB rir_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT rir_test_dirs)
foreach(dir ${rir_test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
