# barcode_retail: retail barcodes with ZXing-cpp 1.4 and zbar 0.23, decoded in
# worker processes so a library crash never reaches the host.
find_package(ZXing REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZBAR REQUIRED IMPORTED_TARGET zbar)

# The decoder libraries, linked only into the worker executable.
add_library(barcode_retail_decoders STATIC zxing_decoder.cc zbar_decoder.cc)
target_link_libraries(barcode_retail_decoders PUBLIC ZXing::ZXing PkgConfig::ZBAR)
target_include_directories(barcode_retail_decoders PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Everything else: GTIN rules, normalisation, localisation, acceptance, workers.
add_library(barcode_retail_core STATIC
  gtin.cc normalise.cc acceptance.cc partial.cc databar_limited.cc localise.cc enhance.cc worker_protocol.cc worker_pool.cc reader.cc reader_views.cc reader_decode.cc reader_config.cc scoring.cc)
target_include_directories(barcode_retail_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(barcode_retail_core PUBLIC checkout_sdk opencv_core opencv_imgproc
  nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})

add_executable(checkout-barcode-worker worker_main.cc worker_protocol.cc)
target_link_libraries(checkout-barcode-worker PRIVATE barcode_retail_decoders)

checkout_add_plugin(barcode_retail KIND barcode_reader
  SOURCES plugin.cc
  DESCRIPTION "Retail barcodes (EAN/UPC, DataBar, ITF, Code 128) with ZXing-cpp and zbar in crash-contained workers")
target_link_libraries(barcode_retail PRIVATE barcode_retail_core)
add_dependencies(barcode_retail checkout-barcode-worker)

add_executable(checkout-barcode checkout_barcode_main.cc)
target_link_libraries(checkout-barcode PRIVATE barcode_retail_core opencv_imgcodecs)
add_dependencies(checkout-barcode checkout-barcode-worker)

# The wrong-read torture set: generated from the DEV photos into a folder, never checked in.
add_library(barcode_retail_torture STATIC torture.cc)
target_link_libraries(barcode_retail_torture PUBLIC barcode_retail_core)
add_executable(checkout-barcode-torture torture_main.cc)
target_link_libraries(checkout-barcode-torture PRIVATE barcode_retail_torture opencv_imgcodecs)
add_dependencies(checkout-barcode-torture checkout-barcode-worker)
