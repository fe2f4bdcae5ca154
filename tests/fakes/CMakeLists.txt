# Fake plugin libraries for tests only, built into build/tests/fakes.
set(FAKE_DIR ${CMAKE_BINARY_DIR}/tests/fakes)
set(flaws NONE CREATE_FAILS THROWS WRONG_ABI NO_ENTRY NULL_ENTRY UNRESOLVED)

function(fake_plugin name)
  cmake_parse_arguments(F "" "" "SOURCES;DEFS;LIBS" ${ARGN})
  add_library(${name} MODULE ${F_SOURCES})
  target_link_libraries(${name} PRIVATE checkout_sdk ${F_LIBS})
  target_compile_definitions(${name} PRIVATE FAKE_NAME="${name}" ${F_DEFS})
  set_target_properties(${name} PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${FAKE_DIR}
    CXX_VISIBILITY_PRESET hidden)
endfunction()

set(flaw_defs)
set(i 0)
foreach(f ${flaws})
  list(APPEND flaw_defs FLAW_${f}=${i})
  math(EXPR i "${i} + 1")
endforeach()
foreach(f ${flaws})
  string(TOLOWER ${f} lower)
  fake_plugin(fake_flaw_${lower} SOURCES fake_broken_plugins.cc DEFS ${flaw_defs} FAKE_FLAW=FLAW_${f})
endforeach()

# Not a shared library at all: dlopen must refuse it by name.
file(WRITE ${FAKE_DIR}/libfake_garbage.so "this is not an ELF file\n")

add_custom_target(fake_plugins ALL)
foreach(f ${flaws})
  string(TOLOWER ${f} lower)
  add_dependencies(fake_plugins fake_flaw_${lower})
endforeach()

# The scripted robot, planner and reader (see fake_scripted_robot.cc).

fake_plugin(fake_robot SOURCES fake_scripted_robot.cc DEFS FAKE_ROLE=1 LIBS nlohmann_json::nlohmann_json)
fake_plugin(fake_planner SOURCES fake_scripted_robot.cc DEFS FAKE_ROLE=2 LIBS nlohmann_json::nlohmann_json)
fake_plugin(fake_reader SOURCES fake_scripted_robot.cc DEFS FAKE_ROLE=3 LIBS nlohmann_json::nlohmann_json)
fake_plugin(fake_robot_abi10 SOURCES fake_scripted_robot.cc DEFS FAKE_ROLE=1 FAKE_ABI_MINOR=0
  LIBS nlohmann_json::nlohmann_json)
fake_plugin(fake_robot_abi11 SOURCES fake_scripted_robot.cc DEFS FAKE_ROLE=1 FAKE_ABI_MINOR=1
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(fake_plugins fake_robot fake_planner fake_reader fake_robot_abi10 fake_robot_abi11)
