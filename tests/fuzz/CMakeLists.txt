# Fuzz targets (libFuzzer entry points). With -DCHECKOUT_FUZZ=ON (clang) each is a
# libFuzzer binary, run by deploy/fuzz.sh; in every other build each is linked
# with replay_main.cc and ctest replays the generated seeds and every input in
# regressions/<target>/ once (seconds).

# checkout_add_fuzz(<name> SOURCES ... [LIBS ...])
# SOURCES: the harness and the files it exercises, compiled into the target (in
# the fuzz build with coverage and sanitizers); LIBS: what they link. Every build
# compiles the same composition (the fuzz build with libFuzzer's main, every
# other with replay_main.cc), so a list that goes stale fails the normal build,
# not only the fuzz build nobody runs in CI (it went stale twice that way).
function(checkout_add_fuzz name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  if(CHECKOUT_FUZZ)
    add_executable(${name} ${F_SOURCES})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${F_SOURCES} replay_main.cc)
  endif()
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/server
                             ${CMAKE_SOURCE_DIR}/server/include)
  target_compile_definitions(${name} PRIVATE CHECKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set_property(GLOBAL APPEND PROPERTY CHECKOUT_FUZZ_TARGETS ${name})
  if(NOT CHECKOUT_FUZZ)
    set(inputs ${CMAKE_BINARY_DIR}/fuzz-seeds/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay_${name} COMMAND ${name} ${inputs} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(fuzz_replay_${name} PROPERTIES FIXTURES_REQUIRED fuzz_seeds TIMEOUT 120)
  endif()
endfunction()

# checkout_http needs nothing beyond Boost and nlohmann-json: link the library
# itself (the fuzz build compiles it with the fuzz flags like everything there).
checkout_add_fuzz(http_request_fuzz SOURCES http_request_fuzz.cc LIBS checkout_http)
# The config loader and the parsers it calls, without the runner, ledger and plugin host.
set(server ${CMAKE_SOURCE_DIR}/server)
checkout_add_fuzz(config_fuzz
  SOURCES config_fuzz.cc ${server}/app/config.cc ${server}/http/auth.cc
          ${server}/checkout/grasp_signals.cc ${server}/checkout/table_check.cc
          ${server}/checkout/push_plan.cc
          ${server}/replication/settings.cc
  LIBS Boost::boost nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(config_fuzz PRIVATE CHECKOUT_VERSION="${PROJECT_VERSION}")
if(TARGET grasp_klingbeil_io)
  set(grasp ${CMAKE_SOURCE_DIR}/plugins/grasp_klingbeil)
  find_package(PNG REQUIRED)
  checkout_add_fuzz(frame_io_fuzz
    SOURCES frame_io_fuzz.cc ${grasp}/frame_io.cc ${grasp}/pcd_reader.cc ${grasp}/image_files.cc
    LIBS Eigen3::Eigen PNG::PNG grasp_klingbeil_tiff)
  target_include_directories(frame_io_fuzz PRIVATE ${grasp})
endif()
if(TARGET barcode_retail_core)
  set(barcode ${CMAKE_SOURCE_DIR}/plugins/barcode_retail)
  checkout_add_fuzz(worker_protocol_fuzz SOURCES worker_protocol_fuzz.cc ${barcode}/worker_protocol.cc)
  checkout_add_fuzz(gs1_fuzz SOURCES gs1_fuzz.cc ${barcode}/gtin.cc ${barcode}/normalise.cc)
  target_include_directories(worker_protocol_fuzz PRIVATE ${barcode})
  target_include_directories(gs1_fuzz PRIVATE ${barcode})

  # Seed corpora, written by the real encoders (see make_seeds.cc).
  add_executable(fuzz_make_seeds make_seeds.cc ${barcode}/worker_protocol.cc)
  target_include_directories(fuzz_make_seeds PRIVATE ${barcode})
  target_link_libraries(fuzz_make_seeds PRIVATE opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
  target_compile_definitions(fuzz_make_seeds PRIVATE CHECKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  if(NOT CHECKOUT_FUZZ)
    add_test(NAME fuzz_seeds COMMAND fuzz_make_seeds ${CMAKE_BINARY_DIR}/fuzz-seeds)
    set_tests_properties(fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
  endif()
endif()

get_property(fuzz_targets GLOBAL PROPERTY CHECKOUT_FUZZ_TARGETS)
add_custom_target(fuzz_all DEPENDS ${fuzz_targets} $<$<TARGET_EXISTS:fuzz_make_seeds>:fuzz_make_seeds>)
