# Tests: one ctest per program.  tests/<area>/test_*.c become tests named
# <area>_<file>; a file named long_*.c becomes a test labelled "long" (physics
# runs, not in CI: ctest -L long).  An area may add tests that need
# arguments or fixtures in tests/<area>/*.cmake, included here.
# The tests that inject faults at the engine's write points (io/h5.h
# gp_h5_fault_hook) link its test build, grainpress_engine_fault; the others
# the engine the grainpress binary links.
set(GP_FAULT_TESTS engine_test_checkpoint_kill engine_test_checkpoint_snapshot_atomic
                    engine_test_checkpoint_prev)
function(gp_add_test_program area src)
  get_filename_component(base ${src} NAME_WE)
  set(name ${area}_${base})
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests
                             ${CMAKE_SOURCE_DIR}/engine/src ${CMAKE_SOURCE_DIR}/engine/src/model
                             ${CMAKE_SOURCE_DIR}/engine/src/io ${HDF5_INCLUDE_DIRS})
  if(name IN_LIST GP_FAULT_TESTS)
    target_compile_definitions(${name} PRIVATE GP_FAULT_INJECTION=1)
    target_link_libraries(${name} PRIVATE grainpress_engine_fault)
  else()
    target_link_libraries(${name} PRIVATE grainpress_engine)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(base MATCHES "^long_")
    set_tests_properties(${name} PROPERTIES LABELS long)
  else()
    set_tests_properties(${name} PROPERTIES LABELS ${area})
  endif()
endfunction()

foreach(area engine runner smoke lint)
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

# grainpress-fault (the binary with the worker's GP_FAULT hooks) is left out
# of a plain build (EXCLUDE_FROM_ALL); the shell tests that kill workers
# run it, so a build with the tests builds it too.
if(TARGET grainpress-fault)
  add_custom_target(grainpress_test_binaries ALL)
  add_dependencies(grainpress_test_binaries grainpress-fault)
endif()
