# Every folder here with a CMakeLists.txt is a plugin (plus its command-line tool).
file(GLOB children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *)
list(SORT children)
foreach(child ${children})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt
     AND (CHECKOUT_PLUGINS STREQUAL "all" OR child IN_LIST CHECKOUT_PLUGINS))
    add_subdirectory(${child})
  endif()
endforeach()
