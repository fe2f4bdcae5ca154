checkout_add_benchmark(plugin_host_bench SOURCES plugin_host_bench.cc LIBS checkout_plugin_host)
target_compile_definitions(plugin_host_bench PRIVATE
  CHECKOUT_BINARY_DIR="${CMAKE_BINARY_DIR}" CHECKOUT_FAKE_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/fakes")
add_dependencies(plugin_host_bench fake_plugins checkout-plugin-worker)
