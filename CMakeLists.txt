cmake_minimum_required(VERSION 3.25)
project(checkoutd VERSION 0.1.0 LANGUAGES C CXX)

# Release with -O2 unless told otherwise: the planner and the simulator are hot.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "" FORCE)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Everything runnable lands in build/bin, every plugin (and its manifest) in
# build/plugins: the server's default plugin folder when run from the build tree.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CHECKOUT_PLUGIN_DIR ${CMAKE_BINARY_DIR}/plugins)

option(CHECKOUT_BUILD_TESTS "Build tests and benchmarks" ON)
# libFuzzer targets in tests/fuzz (deploy/fuzz.sh): clang, with ASan + UBSan over
# every library they link.
option(CHECKOUT_FUZZ "Build tests/fuzz as libFuzzer binaries (CC=clang CXX=clang++)" OFF)
if(CHECKOUT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CHECKOUT_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()
# Which plugins to build ("all", or a list of folder names under plugins/): lets a
# developer iterate on one plugin without configuring the others.
set(CHECKOUT_PLUGINS "all" CACHE STRING "Plugins to build: all, or a ;-list of plugins/ folders")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(CheckoutPlugin)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_subdirectory(server)
add_subdirectory(plugins)
install(DIRECTORY web/ DESTINATION share/checkoutd/web)
install(FILES README.md DESTINATION share/doc/checkoutd)

if(CHECKOUT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()
