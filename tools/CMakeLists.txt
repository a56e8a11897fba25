# The `rir` command line: main.cc dispatches to one rir_<command>.cc each.
file(GLOB rir_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER rir_cli_sources EXCLUDE REGEX "_test\\.cc$")
# The annotator (rir annotate) is a library of its own, so that its server
# can be tested in-process (tests/annotator); it needs the vision library
# and cpp-httplib.
list(FILTER rir_cli_sources EXCLUDE REGEX "/annotate_[^/]*\\.cc$")
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(CPP_HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
endif()
if(NOT TARGET rir_vision OR NOT CPP_HTTPLIB_FOUND)
  list(FILTER rir_cli_sources EXCLUDE REGEX "/rir_annotate\\.cc$")
endif()
if(rir_cli_sources)
  add_executable(rir ${rir_cli_sources})
  target_link_libraries(rir PRIVATE rir_runtime)
  if(TARGET rir_vision)
    target_link_libraries(rir PRIVATE rir_vision)
  endif()
  set_target_properties(rir PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()

if(TARGET rir_vision AND CPP_HTTPLIB_FOUND)
  # The page (tools/annotator/*.html|js|css) is compiled into the binary.
  file(GLOB rir_annotator_assets CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/annotator/*.html
       ${CMAKE_CURRENT_SOURCE_DIR}/annotator/*.css
       ${CMAKE_CURRENT_SOURCE_DIR}/annotator/*.js)
  list(SORT rir_annotator_assets)
  set(rir_assets_header ${CMAKE_BINARY_DIR}/generated/tools/annotator_assets.h)
  string(REPLACE ";" "\\;" rir_assets_arg "${rir_annotator_assets}")
  add_custom_command(
    OUTPUT ${rir_assets_header}
    COMMAND ${CMAKE_COMMAND} -DOUT=${rir_assets_header} "-DINPUTS=${rir_assets_arg}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/annotator/embed_assets.cmake
    DEPENDS ${rir_annotator_assets} ${CMAKE_CURRENT_SOURCE_DIR}/annotator/embed_assets.cmake
    COMMENT "Embedding the annotator page")
  file(GLOB rir_annotate_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/annotate_*.cc)
  list(FILTER rir_annotate_sources EXCLUDE REGEX "_test\\.cc$")
  add_library(rir_annotate STATIC ${rir_annotate_sources} ${rir_assets_header})
  target_include_directories(rir_annotate PUBLIC ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(rir_annotate PUBLIC rir_vision rir_runtime PkgConfig::CPP_HTTPLIB
                        yaml-cpp Threads::Threads)
  if(TARGET rir)
    target_link_libraries(rir PRIVATE rir_annotate)
  endif()
endif()
