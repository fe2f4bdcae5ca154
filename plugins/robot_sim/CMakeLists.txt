# robot_sim: the simulated cell (MuJoCo physics, ray-cast depth and colour cameras)
# as a static core library and the robot_driver plugin; experiments/ holds checkout-sim.
find_package(mujoco REQUIRED)   # its target needs libqhull-dev installed
find_package(ZXing REQUIRED)

add_library(robot_sim_core STATIC
  catalogue.cc contact_model.cc world.cc scene.cc ray_caster.cc depth_camera.cc color_camera.cc noise_rng.cc
  keyed_noise.cc judge.cc label_truth.cc sim_robot.cc sim_robot_grasp.cc sim_robot_push.cc sim_robot_release.cc)
target_include_directories(robot_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The colour frame's per-pixel loops (ray directions, the sensor's read-out) vectorise at
# -O3 once sqrt need not set errno; no contraction into FMA, so every value is the
# scalar code's (camera_test, keyed_noise_test).
set_source_files_properties(color_camera.cc keyed_noise.cc PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-math-errno;-ffp-contract=off")
target_link_libraries(robot_sim_core PUBLIC mujoco::mujoco Eigen3::Eigen nlohmann_json::nlohmann_json
  checkout_sdk opencv_core opencv_imgproc PRIVATE ZXing::ZXing)
target_compile_definitions(robot_sim_core PUBLIC
  CHECKOUT_ROBOT_SIM_ITEMS="${CMAKE_CURRENT_SOURCE_DIR}/items.json"
  CHECKOUT_ROBOT_SIM_NOVEL_ITEMS="${CMAKE_CURRENT_SOURCE_DIR}/novel_items.json")
target_include_directories(robot_sim_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

checkout_add_plugin(robot_sim KIND robot_driver
  DESCRIPTION "Simulated PR2-like cell: MuJoCo 2.2 physics, Kinect-like depth, 2 MP colour camera"
  SOURCES robot_sim_plugin.cc)
target_link_libraries(robot_sim PRIVATE robot_sim_core)

# The experiments (checkout-sim) drive the server's runner, ledger and plugin host:
# their own folder and targets, so the plugin's sources above see only the SDK.
add_subdirectory(experiments)
