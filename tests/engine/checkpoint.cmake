# Checkpoint tests that run tools on the checkpoint test_checkpoint_roundtrip
# leaves behind (ckpt_roundtrip.h5 and .xmf; fixture gp_ckpt_file).  Each is
# added when its tool is installed (hdf5-tools for h5dump, libxml2-utils for
# xmllint) and skipped with a note otherwise.
set_tests_properties(engine_test_checkpoint_roundtrip PROPERTIES FIXTURES_SETUP gp_ckpt_file)

find_program(GP_H5DUMP h5dump)
if(GP_H5DUMP)
  add_test(NAME engine_checkpoint_h5dump
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/engine/checkpoint_h5dump.sh ${GP_H5DUMP}
                   ckpt_roundtrip.h5)
  set_tests_properties(engine_checkpoint_h5dump PROPERTIES
                       FIXTURES_REQUIRED gp_ckpt_file LABELS engine
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
else()
  message(STATUS "h5dump not found: engine_checkpoint_h5dump not added (install hdf5-tools)")
endif()

find_program(GP_XMLLINT xmllint)
if(GP_XMLLINT)
  add_test(NAME engine_checkpoint_xmllint COMMAND ${GP_XMLLINT} --noout ckpt_roundtrip.xmf)
  set_tests_properties(engine_checkpoint_xmllint PROPERTIES
                       FIXTURES_REQUIRED gp_ckpt_file LABELS engine
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
else()
  message(STATUS "xmllint not found: engine_checkpoint_xmllint not added (libxml2-utils)")
endif()
