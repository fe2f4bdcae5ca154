# Integration tests: checkoutd started as a process, driven over loopback HTTP
# and WebSocket with the scripted fake plugins; and the operator page in
# headless Chromium.
checkout_add_test(checkoutd_integration_test SOURCES checkout_api_test.cc LIBS checkout_http)
add_dependencies(checkoutd_integration_test checkoutd fake_plugins)
checkout_add_test(operator_page_browser_test SOURCES operator_page_test.cc LIBS nlohmann_json::nlohmann_json Boost::boost)
add_dependencies(operator_page_browser_test checkoutd fake_plugins)
checkout_add_test(checkoutd_hardening_test SOURCES hardening_test.cc LIBS checkout_http)
add_dependencies(checkoutd_hardening_test checkoutd fake_plugins)
# Three stores shipping into one real PostgreSQL (skips without Debian's postgresql).
checkout_add_test(chain_replication_test SOURCES chain_replication_test.cc LIBS checkout_http checkout_replication)
add_dependencies(chain_replication_test checkoutd checkout-chain fake_plugins)

# checkout-kill-test: SIGKILLs at random points of robot_sim checkouts, restart,
# ledger checks (see kill_test.cc). The full run (100 kills) is a tool; ctest runs
# nothing of it: a few kills took over 10 min with robot_sim on 2 cores.
if(TARGET robot_sim AND TARGET grasp_klingbeil AND TARGET barcode_retail)
  add_executable(checkout-kill-test kill_test.cc)
  target_link_libraries(checkout-kill-test PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json Boost::boost Threads::Threads)
  target_include_directories(checkout-kill-test PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(checkout-kill-test PRIVATE
    CHECKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CHECKOUT_BINARY_DIR="${CMAKE_BINARY_DIR}"
    CHECKOUT_PLUGIN_DIR="${CHECKOUT_PLUGIN_DIR}"
    CHECKOUT_FAKE_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/fakes")
endif()
# Isolated plugins that crash, hang and answer garbage, per kind (issue 13, finding 2).
checkout_add_test(checkoutd_isolation_test SOURCES isolation_test.cc LIBS checkout_http)
add_dependencies(checkoutd_isolation_test checkoutd checkout-plugin-worker fake_plugins)
