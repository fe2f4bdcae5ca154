add_library(checkout_plugin_host STATIC plugin_host.cc worker_protocol.cc worker_process.cc isolated_plugins.cc)
target_include_directories(checkout_plugin_host PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(checkout_plugin_host PUBLIC checkout_sdk PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

# The child process an isolated plugin runs in (isolated_plugins.h).
add_executable(checkout-plugin-worker plugin_worker_main.cc)
target_link_libraries(checkout-plugin-worker PRIVATE checkout_plugin_host)
install(TARGETS checkout-plugin-worker RUNTIME DESTINATION bin)
