# checkout_add_test(<name> SOURCES ... [LIBS ...]): one GoogleTest binary, one
# ctest entry per test case (gtest_discover_tests), run from the repo root so
# tests can find ../shared/data.
function(checkout_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    CHECKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CHECKOUT_BINARY_DIR="${CMAKE_BINARY_DIR}"
    CHECKOUT_PLUGIN_DIR="${CHECKOUT_PLUGIN_DIR}"
    CHECKOUT_FAKE_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/fakes")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

# checkout_add_benchmark(<name> SOURCES ... [LIBS ...]): a Google Benchmark binary
# (not run by ctest; deploy/bench.sh runs them all and reports medians).
function(checkout_add_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    CHECKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CHECKOUT_PLUGIN_DIR="${CHECKOUT_PLUGIN_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

include(GoogleTest)

# Every sub-folder with a CMakeLists.txt (fakes, server/..., plugins/..., bench/...).
function(checkout_add_test_dirs dir)
  file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${dir} ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*)
  list(SORT children)
  foreach(child ${children})
    # Plugin tests and benchmarks follow the CHECKOUT_PLUGINS selection.
    if(dir STREQUAL "plugins" OR dir STREQUAL "bench")
      if(EXISTS ${CMAKE_SOURCE_DIR}/plugins/${child} AND NOT CHECKOUT_PLUGINS STREQUAL "all"
         AND NOT child IN_LIST CHECKOUT_PLUGINS)
        continue()
      endif()
    endif()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${child}/CMakeLists.txt)
      add_subdirectory(${dir}/${child})
    endif()
  endforeach()
endfunction()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fakes/CMakeLists.txt)
  add_subdirectory(fakes)
endif()
checkout_add_test_dirs(server)
checkout_add_test_dirs(plugins)
checkout_add_test_dirs(bench)
add_subdirectory(fuzz)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()
