# The paper's table (grainpress report --paper) on synthetic summary rows.
# Its own find_program: the area's *.cmake are included in name order, so
# paper.cmake comes before runner.cmake, whose GP_BASH a first configure
# has not found yet.
find_program(GP_BASH bash)
find_program(GP_SQLITE3 sqlite3)
if(GP_BASH AND GP_SQLITE3)
  add_test(NAME runner_paper
           COMMAND ${GP_BASH} ${CMAKE_CURRENT_LIST_DIR}/paper.sh $<TARGET_FILE:grainpress>
                   ${CMAKE_SOURCE_DIR})
  set_tests_properties(runner_paper PROPERTIES LABELS runner TIMEOUT 120
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
