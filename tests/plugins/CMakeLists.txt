# Plugin loading tests. The fixture libraries below are test code, not
# product plugins: they go to a test-only folder, never to the plugin folder
# the loader searches by default.
set(RIR_FIXTURE_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/fixtures)

set(rir_fixture_names good wrong_abi no_register no_header duplicate
                      throw_open throw_register)
set(rir_fixture_targets)
foreach(fixture ${rir_fixture_names})
  set(target rir_fixture_${fixture})
  add_library(${target} MODULE fixtures/fixture_${fixture}.cc)
  target_link_libraries(${target} PRIVATE rir_runtime)
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME rir_fixture_${fixture}
    LIBRARY_OUTPUT_DIRECTORY ${RIR_FIXTURE_PLUGIN_DIR})
  list(APPEND rir_fixture_targets ${target})
endforeach()

rir_test(plugins_loader_test SOURCES plugin_loader_test.cc
  DEPS rir_runtime LABELS plugins)
rir_test(plugins_header_check_test SOURCES header_check_test.cc
  DEPS rir_runtime LABELS plugins)
rir_test(plugins_throw_in_open_test SOURCES throw_in_open_test.cc
  DEPS rir_runtime LABELS plugins)
foreach(test plugins_loader_test plugins_throw_in_open_test)
  add_dependencies(${test} ${rir_fixture_targets})
  target_compile_definitions(${test} PRIVATE
    RIR_FIXTURE_PLUGIN_DIR="${RIR_FIXTURE_PLUGIN_DIR}")
endforeach()

# Every node type of every product plugin: contract and defaults are valid.
rir_test(plugins_defaults_test SOURCES defaults_test.cc
  DEPS rir_runtime LABELS plugins)
get_property(rir_product_plugins GLOBAL PROPERTY RIR_PLUGIN_TARGETS)
if(rir_product_plugins)
  add_dependencies(plugins_defaults_test ${rir_product_plugins})
endif()
