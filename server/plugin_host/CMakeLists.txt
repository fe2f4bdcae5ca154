add_library(checkout_plugin_host STATIC plugin_host.cc)
target_include_directories(checkout_plugin_host PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(checkout_plugin_host PUBLIC checkout_sdk PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
