# checkout-sim and its experiment code: they load the plugins through the server's
# plugin host and run checkouts through the server's runner and ledger, so they live
# outside the plugin (which sees only the SDK).
if(NOT TARGET checkout_plugin_host)
  return()
endif()

add_library(robot_sim_experiments STATIC grasp_experiment.cc experiment_report.cc)
target_include_directories(robot_sim_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(robot_sim_experiments PUBLIC robot_sim_core checkout_plugin_host checkout_perception nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs)
if(TARGET checkout_runner)
  target_sources(robot_sim_experiments PRIVATE checkout_experiment.cc)
  target_link_libraries(robot_sim_experiments PUBLIC checkout_runner)
  target_compile_definitions(robot_sim_experiments PUBLIC CHECKOUT_SIM_HAS_RUNNER)
endif()

add_executable(checkout-sim checkout_sim_main.cc)
target_link_libraries(checkout-sim PRIVATE robot_sim_experiments)
if(TARGET checkout_runner)
  # --runner-config: checkoutd's own reader of its config's "runner" section
  # (server/app is built whenever the runner is).
  target_link_libraries(checkout-sim PRIVATE checkout_app)
endif()
target_compile_definitions(checkout-sim PRIVATE CHECKOUT_PLUGIN_DIR="${CHECKOUT_PLUGIN_DIR}")
add_dependencies(checkout-sim robot_sim)
foreach(p grasp_klingbeil barcode_retail)
  if(TARGET ${p})
    add_dependencies(checkout-sim ${p})
  endif()
endforeach()
