# Fuzz targets (libFuzzer entry points). With -DCHECKOUT_FUZZ=ON (clang) each is a
# libFuzzer binary, run by deploy/fuzz.sh; in every other build each is linked
# with replay_main.cc and ctest replays the generated seeds and every input in
# regressions/<target>/ once (seconds).

# checkout_add_fuzz(<name> SOURCES ... LIBS ... [FUZZ_SOURCES ...] [FUZZ_LIBS ...])
# The fuzz build compiles only FUZZ_SOURCES (the files a target exercises, with
# coverage and sanitizers) and links FUZZ_LIBS; every other build links LIBS.
function(checkout_add_fuzz name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;FUZZ_SOURCES;FUZZ_LIBS" ${ARGN})
  if(CHECKOUT_FUZZ)
    add_executable(${name} ${F_SOURCES} ${F_FUZZ_SOURCES})
    target_link_libraries(${name} PRIVATE ${F_FUZZ_LIBS})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${F_SOURCES} replay_main.cc)
    target_link_libraries(${name} PRIVATE ${F_LIBS})
  endif()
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

set(http ${CMAKE_SOURCE_DIR}/server/http)
# checkout_http has no dependency beyond Boost and nlohmann-json, so the fuzz build
# links the library itself (compiled with the fuzz flags like everything there):
# a list of its sources here went stale once already.
checkout_add_fuzz(http_request_fuzz SOURCES http_request_fuzz.cc LIBS checkout_http
  FUZZ_LIBS checkout_http)
checkout_add_fuzz(config_fuzz SOURCES config_fuzz.cc LIBS checkout_app
  FUZZ_SOURCES ${CMAKE_SOURCE_DIR}/server/app/config.cc ${http}/auth.cc
               ${CMAKE_SOURCE_DIR}/server/checkout/grasp_signals.cc
               ${CMAKE_SOURCE_DIR}/server/checkout/table_check.cc
               ${CMAKE_SOURCE_DIR}/server/replication/settings.cc
  FUZZ_LIBS Boost::boost nlohmann_json::nlohmann_json Eigen3::Eigen)
if(CHECKOUT_FUZZ)
  target_compile_definitions(config_fuzz PRIVATE CHECKOUT_VERSION="${PROJECT_VERSION}")
endif()
if(TARGET grasp_klingbeil_io)
  set(grasp ${CMAKE_SOURCE_DIR}/plugins/grasp_klingbeil)
  find_package(PNG REQUIRED)
  find_package(TIFF REQUIRED)
  checkout_add_fuzz(frame_io_fuzz SOURCES frame_io_fuzz.cc LIBS grasp_klingbeil_io
    FUZZ_SOURCES ${grasp}/frame_io.cc ${grasp}/pcd_reader.cc ${grasp}/image_files.cc
    FUZZ_LIBS Eigen3::Eigen PNG::PNG TIFF::TIFF)
  if(CHECKOUT_FUZZ)
    find_package(PCL 1.13 REQUIRED COMPONENTS common io)
    target_include_directories(frame_io_fuzz PRIVATE ${grasp})
    target_include_directories(frame_io_fuzz SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  endif()
endif()
if(TARGET barcode_retail_core)
  set(barcode ${CMAKE_SOURCE_DIR}/plugins/barcode_retail)
  checkout_add_fuzz(worker_protocol_fuzz SOURCES worker_protocol_fuzz.cc LIBS barcode_retail_core
    FUZZ_SOURCES ${barcode}/worker_protocol.cc)
  checkout_add_fuzz(gs1_fuzz SOURCES gs1_fuzz.cc LIBS barcode_retail_core
    FUZZ_SOURCES ${barcode}/gtin.cc ${barcode}/normalise.cc)
  if(CHECKOUT_FUZZ)
    target_include_directories(worker_protocol_fuzz PRIVATE ${barcode})
    target_include_directories(gs1_fuzz PRIVATE ${barcode})
  endif()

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
