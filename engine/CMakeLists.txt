# libgrainpress_engine: the physics.  No SQLite, no CLI, no plotting here.
# src/: run.c composes model/ and observe/; io/ (checkpoints, snapshots)
# sits on top.  Internal headers are included by their path below src/
# ("model/state.h", "io/h5.h").
#
# Two libraries from one set of objects: grainpress_engine, which the
# grainpress binary links, and grainpress_engine_fault, the test build, in
# which the files with fault points (io/h5.h: gp_h5_fault_hook) are
# compiled again with GP_FAULT_INJECTION.  The second is built only for the
# tests (EXCLUDE_FROM_ALL: a target the tests link).
file(GLOB_RECURSE GP_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
set(GP_ENGINE_FAULT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/io/h5.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/io/checkpoint.c ${CMAKE_CURRENT_SOURCE_DIR}/src/io/snapshot.c)
list(REMOVE_ITEM GP_ENGINE_SOURCES ${GP_ENGINE_FAULT_SOURCES})

function(gp_engine_settings target scope)
  target_include_directories(${target} ${scope} ${CMAKE_CURRENT_SOURCE_DIR}/include
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(${target} PRIVATE
    GP_VERSION="${PROJECT_VERSION}" GP_BUILD_TYPE="${CMAKE_BUILD_TYPE}" ${HDF5_DEFINITIONS})
  target_link_libraries(${target} ${scope} GSL::gsl OpenMP::OpenMP_C ${HDF5_C_LIBRARIES} m)
  target_link_libraries(${target} PRIVATE gp_revision_h)
endfunction()

add_library(grainpress_engine_objects OBJECT ${GP_ENGINE_SOURCES})
gp_engine_settings(grainpress_engine_objects PUBLIC)
add_library(grainpress_engine STATIC $<TARGET_OBJECTS:grainpress_engine_objects>
            ${GP_ENGINE_FAULT_SOURCES})
gp_engine_settings(grainpress_engine PUBLIC)
add_library(grainpress_engine_fault STATIC EXCLUDE_FROM_ALL
            $<TARGET_OBJECTS:grainpress_engine_objects> ${GP_ENGINE_FAULT_SOURCES})
gp_engine_settings(grainpress_engine_fault PUBLIC)
target_compile_definitions(grainpress_engine_fault PRIVATE GP_FAULT_INJECTION=1)

# The force loop's block kernel (contact.h gp_contact_block) vectorises only
# when sqrt need not set errno and the cap's select may be if-converted.
# Neither changes a result: sqrt never sees a negative here, and no code
# reads FP exception flags (docs/performance.md).
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/model/forces.c PROPERTIES
    COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
endif()
