# Load benchmark of the HTTP layer against a real checkoutd with fake plugins.
checkout_add_benchmark(http_load_bench SOURCES http_load_bench.cc load_client.cc
  LIBS checkout_http)
target_compile_definitions(http_load_bench PRIVATE
  CHECKOUT_BINARY_DIR="${CMAKE_BINARY_DIR}"
  CHECKOUT_FAKE_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/fakes")
add_dependencies(http_load_bench checkoutd fake_plugins)
