checkout_add_benchmark(barcode_retail_bench
  SOURCES barcode_retail_bench.cc
  LIBS barcode_retail_core opencv_imgcodecs)
target_compile_definitions(barcode_retail_bench PRIVATE CHECKOUT_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(barcode_retail_bench checkout-barcode-worker)
