# checkoutd's main: configuration, logging and the adapter from ledger + lanes
# to the HTTP layer's backend interface.
add_library(checkout_app STATIC config.cc config_help.cc log.cc api_adapter.cc finished_cache.cc)
target_include_directories(checkout_app PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(checkout_app PUBLIC checkout_runner checkout_http checkout_replication)
target_compile_definitions(checkout_app PUBLIC CHECKOUT_VERSION="${PROJECT_VERSION}"
  PRIVATE CHECKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(checkoutd main.cc)
target_link_libraries(checkoutd PRIVATE checkout_app)
install(TARGETS checkoutd RUNTIME DESTINATION bin)
