# Tests: one ctest per program.  tests/<area>/test_*.c become tests named
# <area>_<file>; a file named long_*.c becomes a test labelled "long" (physics
# runs, not in CI: ctest -L long).  An area may add tests that need
# arguments or fixtures in tests/<area>/*.cmake, included here.
function(gp_add_test_program area src)
  get_filename_component(base ${src} NAME_WE)
  set(name ${area}_${base})
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests
                             ${CMAKE_SOURCE_DIR}/engine/src ${CMAKE_SOURCE_DIR}/engine/src/model
                             ${CMAKE_SOURCE_DIR}/engine/src/io ${HDF5_INCLUDE_DIRS})
  target_link_libraries(${name} PRIVATE grainpress_engine)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(base MATCHES "^long_")
    set_tests_properties(${name} PROPERTIES LABELS long)
  else()
    set_tests_properties(${name} PROPERTIES LABELS ${area})
  endif()
endfunction()

foreach(area engine runner smoke)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/test_*.c
                                   ${CMAKE_CURRENT_SOURCE_DIR}/${area}/long_*.c)
  foreach(src ${srcs})
    gp_add_test_program(${area} ${src})
  endforeach()
  file(GLOB extras CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cmake)
  foreach(extra ${extras})
    include(${extra})
  endforeach()
endforeach()
