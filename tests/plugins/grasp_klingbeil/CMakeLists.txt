checkout_add_test(grasp_klingbeil_planner_test
  SOURCES planner_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_core)
checkout_add_test(grasp_klingbeil_support_plane_test
  SOURCES support_plane_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_core)
checkout_add_test(grasp_klingbeil_top_down_view_test
  SOURCES top_down_view_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_core)
checkout_add_test(grasp_klingbeil_unseen_space_test
  SOURCES unseen_space_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_core)
checkout_add_test(grasp_klingbeil_gripper_collision_test
  SOURCES gripper_collision_test.cc
  LIBS grasp_klingbeil_core)
checkout_add_test(grasp_klingbeil_item_blobs_test
  SOURCES item_blobs_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_core)
checkout_add_test(grasp_klingbeil_edge_fit_test
  SOURCES edge_fit_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_core)
checkout_add_test(grasp_klingbeil_planar_grasps_test
  SOURCES planar_grasps_test.cc
  LIBS grasp_klingbeil_core)
checkout_add_test(grasp_klingbeil_ranking_test
  SOURCES ranking_test.cc
  LIBS grasp_klingbeil_core)

find_package(PCL 1.13 REQUIRED COMPONENTS common io features)
# The planner's normals against PCL's, which they replace.
checkout_add_test(grasp_klingbeil_surface_normals_test
  SOURCES surface_normals_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_io pcl_common pcl_features)
target_include_directories(grasp_klingbeil_surface_normals_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
checkout_add_test(grasp_klingbeil_frame_io_test
  SOURCES frame_io_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_io pcl_common pcl_io opencv_imgcodecs)
target_include_directories(grasp_klingbeil_frame_io_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

checkout_add_test(grasp_klingbeil_image_files_test
  SOURCES image_files_test.cc
  LIBS grasp_klingbeil_io opencv_core opencv_imgcodecs)

checkout_add_test(grasp_klingbeil_scenes_test
  SOURCES scenes_test.cc
  LIBS grasp_klingbeil_eval)

# Loads the built .so through the server's plugin host.
if(TARGET checkout_plugin_host)
  checkout_add_test(grasp_klingbeil_plugin_host_test
    SOURCES plugin_host_test.cc synthetic_frames.cc
    LIBS checkout_plugin_host grasp_klingbeil_core)
  add_dependencies(grasp_klingbeil_plugin_host_test grasp_klingbeil)
endif()

checkout_add_test(grasp_klingbeil_paper_orientation_test
  SOURCES paper_orientation_test.cc
  LIBS grasp_klingbeil_core)

checkout_add_test(grasp_klingbeil_work_sharing_test
  SOURCES work_sharing_test.cc
  LIBS grasp_klingbeil_core)

checkout_add_test(grasp_klingbeil_pcd_reader_test
  SOURCES pcd_reader_test.cc
  LIBS grasp_klingbeil_io pcl_common pcl_io)
target_include_directories(grasp_klingbeil_pcd_reader_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

checkout_add_test(grasp_klingbeil_overlay_module_test
  SOURCES overlay_module_test.cc synthetic_frames.cc
  LIBS grasp_klingbeil_draw ${CMAKE_DL_LIBS})
target_compile_definitions(grasp_klingbeil_overlay_module_test PRIVATE
  GRASP_KLINGBEIL_OVERLAY_MODULE="$<TARGET_FILE:grasp_klingbeil_overlay>")
add_dependencies(grasp_klingbeil_overlay_module_test grasp_klingbeil_overlay)

# The tool's start-up libraries (no timing: which libraries it names, by readelf).
find_program(CHECKOUT_READELF readelf REQUIRED)
add_test(NAME CheckoutGrasp.StartsWithoutTiffOpenCvOrPcl
  COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:checkout-grasp> -DREADELF=${CHECKOUT_READELF}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/checkout_grasp_libs_test.cmake)
