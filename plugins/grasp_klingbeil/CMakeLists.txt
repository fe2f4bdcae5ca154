# grasp_klingbeil: Klingbeil et al. 2011 grasp selection as a grasp-planner plugin,
# its command-line tool checkout-grasp and an evaluation tool for labelled scenes.
find_package(PCL 1.13 REQUIRED COMPONENTS common segmentation)

# The planner algorithm, without PCL (its normals are computed as PCL's integral-image
# AVERAGE_DEPTH_CHANGE, surface_normals.cc; a test compares the two).
add_library(grasp_klingbeil_core STATIC
  planner_config.cc
  planning_image.cc
  surface_normals.cc
  search_lines.cc
  planar_grasps.cc
  robust_grasps.cc
  paper_orientation.cc
  gripper_collision.cc
  edge_fit.cc
  item_blobs.cc
  plan_view.cc
  planner.cc
  ranking.cc
  top_down_view.cc
  unseen_space.cc
  support_plane.cc
  work_sharing.cc)
target_include_directories(grasp_klingbeil_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grasp_klingbeil_core
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)

# Files in (for the tools, tests and benchmarks; not the plugin). PCD files are
# read by our own reader: PCL's I/O library pulls in VTK. Images go through
# libpng/libtiff directly: Debian's OpenCV imgcodecs loads ~120 libraries.
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)
# libtiff is opened by its SONAME on the first TIFF read (image_files.cc), not
# linked: its eight libraries cost every checkout-grasp process ~5 ms of loading.
get_filename_component(grasp_klingbeil_tiff_file "${TIFF_LIBRARY}" REALPATH)
get_filename_component(grasp_klingbeil_tiff_file "${grasp_klingbeil_tiff_file}" NAME)
string(REGEX MATCH "^lib[^.]+\\.so\\.[0-9]+" grasp_klingbeil_tiff_soname "${grasp_klingbeil_tiff_file}")
if(NOT grasp_klingbeil_tiff_soname)
  message(FATAL_ERROR "libtiff: no SONAME in '${grasp_klingbeil_tiff_file}' (from ${TIFF_LIBRARY})")
endif()
add_library(grasp_klingbeil_tiff INTERFACE)
target_include_directories(grasp_klingbeil_tiff INTERFACE ${TIFF_INCLUDE_DIRS})
target_compile_definitions(grasp_klingbeil_tiff INTERFACE
  CHECKOUT_LIBTIFF_SONAME="${grasp_klingbeil_tiff_soname}")
target_link_libraries(grasp_klingbeil_tiff INTERFACE ${CMAKE_DL_LIBS})
add_library(grasp_klingbeil_io STATIC
  frame_io.cc pcd_reader.cc image_files.cc grasp_json.cc cli_args.cc)
target_link_libraries(grasp_klingbeil_io
  PUBLIC grasp_klingbeil_core
  PRIVATE nlohmann_json::nlohmann_json PNG::PNG grasp_klingbeil_tiff)

# Pictures out: the overlay PNG, drawn with OpenCV core + imgproc.
add_library(grasp_klingbeil_draw STATIC overlay.cc)
target_link_libraries(grasp_klingbeil_draw
  PUBLIC grasp_klingbeil_io
  PRIVATE opencv_core opencv_imgproc)

# The same as a module that checkout-grasp loads only for --png: loading OpenCV
# and what it needs (TBB, LAPACK, X11, ...) took ~20 ms of every process (issue 15).
add_library(grasp_klingbeil_overlay MODULE overlay_module.cc)
target_link_libraries(grasp_klingbeil_overlay PRIVATE grasp_klingbeil_draw)
set_target_properties(grasp_klingbeil_overlay PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/checkout-grasp)

# Ground truth of the DEV scenes (PCL RANSAC planes) for the evaluation tool and tests.
add_library(grasp_klingbeil_eval STATIC scene_check.cc)
target_include_directories(grasp_klingbeil_eval SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(grasp_klingbeil_eval
  PUBLIC grasp_klingbeil_draw
  PRIVATE pcl_common pcl_segmentation)

checkout_add_plugin(grasp_klingbeil KIND grasp_planner
  DESCRIPTION "Klingbeil et al. 2011 grasp selection on organized depth frames"
  SOURCES plugin.cc)
target_link_libraries(grasp_klingbeil PRIVATE grasp_klingbeil_core)

include(GNUInstallDirs)
add_executable(checkout-grasp checkout_grasp_main.cc)
target_link_libraries(checkout-grasp PRIVATE grasp_klingbeil_io ${CMAKE_DL_LIBS})
add_dependencies(checkout-grasp grasp_klingbeil_overlay)
# dlopen finds the overlay module through the tool's run path, in the build tree
# and installed.
set_target_properties(checkout-grasp PROPERTIES
  BUILD_RPATH "$ORIGIN/../lib/checkout-grasp"
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}/checkout-grasp")

add_executable(checkout-grasp-eval scene_eval_main.cc)
target_link_libraries(checkout-grasp-eval PRIVATE grasp_klingbeil_eval)

install(TARGETS checkout-grasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS grasp_klingbeil_overlay LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/checkout-grasp)
