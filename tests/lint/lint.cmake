# Lint: the import rules of engine/ and runner/ (check_includes.sh: rooms,
# no upward include, no circle of files, modules or rooms), the print edge
# of the runner (check_prints.sh: only runner/cli/ writes to the terminal
# or picks an exit status), and each checker's own test on the small trees
# of fixtures/, so that it can fail.  Known import violations are listed in
# known_cycles, which only shrinks.
find_program(GP_SH sh)
if(GP_SH)
  add_test(NAME lint_includes
           COMMAND ${GP_SH} ${CMAKE_CURRENT_LIST_DIR}/check_includes.sh ${CMAKE_SOURCE_DIR})
  add_test(NAME lint_includes_selftest
           COMMAND ${GP_SH} ${CMAKE_CURRENT_LIST_DIR}/selftest.sh
                   ${CMAKE_CURRENT_BINARY_DIR}/lint_includes_selftest.d)
  add_test(NAME lint_prints
           COMMAND ${GP_SH} ${CMAKE_CURRENT_LIST_DIR}/check_prints.sh ${CMAKE_SOURCE_DIR})
  add_test(NAME lint_prints_selftest
           COMMAND ${GP_SH} ${CMAKE_CURRENT_LIST_DIR}/prints_selftest.sh
                   ${CMAKE_CURRENT_BINARY_DIR}/lint_prints_selftest.d)
  set_tests_properties(lint_includes lint_includes_selftest lint_prints lint_prints_selftest
                       PROPERTIES LABELS lint TIMEOUT 60)
else()
  message(WARNING "sh not found: the lint tests are skipped")
endif()
