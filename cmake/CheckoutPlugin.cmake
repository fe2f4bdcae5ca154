# checkout_add_plugin(<name> KIND <grasp_planner|barcode_reader|robot_driver>
#                     SOURCES ... [DESCRIPTION "..."])
# Builds lib<name>.so as a MODULE (dlopen only) into CHECKOUT_PLUGIN_DIR, with
# hidden visibility except the entry point, and writes the JSON manifest
# <name>.json beside it so the server can list plugins without loading them.
function(checkout_add_plugin name)
  cmake_parse_arguments(P "" "KIND;DESCRIPTION" "SOURCES" ${ARGN})
  add_library(${name} MODULE ${P_SOURCES})
  target_link_libraries(${name} PRIVATE checkout_sdk)
  set_target_properties(${name} PROPERTIES
    PREFIX "lib"
    LIBRARY_OUTPUT_DIRECTORY ${CHECKOUT_PLUGIN_DIR}
    CXX_VISIBILITY_PRESET hidden
    C_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${name} PRIVATE -Wl,--no-undefined)
  set(manifest "{\n  \"name\": \"${name}\",\n  \"kind\": \"${P_KIND}\",\n  \"version\": \"${PROJECT_VERSION}\",\n  \"abi_major\": 1,\n  \"library\": \"lib${name}.so\",\n  \"description\": \"${P_DESCRIPTION}\"\n}\n")
  file(GENERATE OUTPUT ${CHECKOUT_PLUGIN_DIR}/${name}.json CONTENT "${manifest}")
  install(TARGETS ${name} LIBRARY DESTINATION lib/checkoutd/plugins)
  install(FILES ${CHECKOUT_PLUGIN_DIR}/${name}.json DESTINATION lib/checkoutd/plugins)
endfunction()
