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
