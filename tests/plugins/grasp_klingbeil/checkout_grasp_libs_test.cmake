# checkout-grasp starts with only the libraries every run needs (issue 15): what
# only --png (OpenCV, in the overlay module) or a TIFF input (libtiff, opened by
# image_files.cc) uses is loaded when asked for, and PCL/VTK never.
# Run as: cmake -DBIN=<checkout-grasp> -DREADELF=<readelf> -P checkout_grasp_libs_test.cmake
execute_process(COMMAND ${READELF} -d ${BIN} OUTPUT_VARIABLE dyn RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "readelf -d ${BIN} failed (${rc})")
endif()
string(REGEX MATCHALL "\\(NEEDED\\)[^[]*\\[([^]]+)\\]" needed "${dyn}")
if(NOT needed)
  message(FATAL_ERROR "no NEEDED entries read from ${BIN}: ${dyn}")
endif()
foreach(entry IN LISTS needed)
  foreach(lib tiff opencv pcl vtk)
    if(entry MATCHES "lib${lib}")
      message(FATAL_ERROR "checkout-grasp links ${entry}: it must load lib${lib} only when used")
    endif()
  endforeach()
endforeach()
list(LENGTH needed count)
message(STATUS "checkout-grasp needs ${count} libraries directly: ${needed}")
