checkout_add_benchmark(grasp_klingbeil_bench
  SOURCES planner_bench.cc ${CMAKE_SOURCE_DIR}/tests/plugins/grasp_klingbeil/synthetic_frames.cc
  LIBS grasp_klingbeil_io)
target_include_directories(grasp_klingbeil_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/plugins/grasp_klingbeil)
