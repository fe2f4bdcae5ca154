# The checkout runner: the state machine, lanes, the event journal and artifacts.
# checkoutd and the simulator's experiment tool (checkout-sim) both link it.
add_library(checkout_runner STATIC event_bus.cc journal.cc artifacts.cc checkout_runner.cc lane_manager.cc
  scan_evidence.cc)
target_include_directories(checkout_runner PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(checkout_runner PUBLIC checkout_ledger checkout_plugin_host Threads::Threads
  PRIVATE ${OpenCV_LIBS})
target_include_directories(checkout_runner SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
