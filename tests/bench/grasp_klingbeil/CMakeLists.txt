checkout_add_benchmark(grasp_klingbeil_bench
  SOURCES planner_bench.cc
  LIBS grasp_klingbeil_io)
