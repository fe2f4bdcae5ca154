# What the runner infers from a robot's sensors (gripper signals, depth frames),
# alone so that experiments and tests can judge recorded signals with it.
add_library(checkout_perception STATIC grasp_signals.cc table_check.cc table_footprint.cc lost_items.cc grasp_faces.cc push_plan.cc
  set_aside.cc)
target_include_directories(checkout_perception PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(checkout_perception PUBLIC checkout_sdk nlohmann_json::nlohmann_json)

# The checkout runner: the state machine, lanes, the event journal and artifacts.
# checkoutd and the simulator's experiment tool (checkout-sim) both link it.
add_library(checkout_runner STATIC event_bus.cc journal.cc artifacts.cc checkout_runner.cc checkout_run_scan.cc lane_manager.cc
  scan_evidence.cc scan_loop.cc)
target_include_directories(checkout_runner PUBLIC ${CMAKE_SOURCE_DIR}/server)
target_link_libraries(checkout_runner PUBLIC checkout_perception checkout_ledger checkout_plugin_host Threads::Threads
  PRIVATE ${OpenCV_LIBS})
target_include_directories(checkout_runner SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Lanes start checkout-plugin-worker for isolated plugins: build it with them.
add_dependencies(checkout_runner checkout-plugin-worker)
