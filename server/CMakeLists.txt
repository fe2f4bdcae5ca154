# The plugin SDK: headers only, C at the boundary. Plugins link this and nothing
# else of the server.
add_library(checkout_sdk INTERFACE)
target_include_directories(checkout_sdk INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# Layers, bottom up: plugin_host and ledger know nothing of each other;
# replication ships the ledger to the chain's PostgreSQL; checkout
# (the runner) uses both; http serves the runner; app is checkoutd's main.
foreach(part plugin_host ledger replication checkout http app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
