# robot_sim: the simulated cell (MuJoCo physics, ray-cast depth and colour cameras)
# as a static core library, the robot_driver plugin, and the checkout-sim tool.
find_package(mujoco REQUIRED)   # its target needs libqhull-dev installed
find_package(ZXing REQUIRED)

add_library(robot_sim_core STATIC
  catalogue.cc world.cc scene.cc ray_caster.cc depth_camera.cc color_camera.cc sim_robot.cc)
target_include_directories(robot_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(robot_sim_core PUBLIC mujoco::mujoco Eigen3::Eigen nlohmann_json::nlohmann_json
  checkout_sdk opencv_core opencv_imgproc PRIVATE ZXing::ZXing)
target_compile_definitions(robot_sim_core PUBLIC
  CHECKOUT_ROBOT_SIM_ITEMS="${CMAKE_CURRENT_SOURCE_DIR}/items.json")
target_include_directories(robot_sim_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

checkout_add_plugin(robot_sim KIND robot_driver
  DESCRIPTION "Simulated PR2-like cell: MuJoCo 2.2 physics, Kinect-like depth, 2 MP colour camera"
  SOURCES robot_sim_plugin.cc)
target_link_libraries(robot_sim PRIVATE robot_sim_core)

# checkout-sim needs the server's plugin host (and, for checkouts, its runner).
if(TARGET checkout_plugin_host)
  add_executable(checkout-sim checkout_sim_main.cc grasp_experiment.cc experiment_report.cc)
  target_link_libraries(checkout-sim PRIVATE robot_sim_core checkout_plugin_host nlohmann_json::nlohmann_json
    opencv_core opencv_imgproc opencv_imgcodecs)
  target_compile_definitions(checkout-sim PRIVATE CHECKOUT_PLUGIN_DIR="${CHECKOUT_PLUGIN_DIR}")
  add_dependencies(checkout-sim robot_sim)
  if(TARGET checkout_runner)
    target_sources(checkout-sim PRIVATE checkout_experiment.cc)
    target_link_libraries(checkout-sim PRIVATE checkout_runner)
    target_compile_definitions(checkout-sim PRIVATE CHECKOUT_SIM_HAS_RUNNER)
  endif()
  foreach(p grasp_klingbeil barcode_retail)
    if(TARGET ${p})
      add_dependencies(checkout-sim ${p})
    endif()
  endforeach()
endif()
