# libgrainpress_engine: the physics.  No SQLite, no CLI, no plotting here.
# src/: run.c composes model/ and observe/; io/ (checkpoints, snapshots)
# sits on top.  Internal headers are included by their path below src/
# ("model/state.h", "io/h5.h").
file(GLOB_RECURSE GP_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
add_library(grainpress_engine STATIC ${GP_ENGINE_SOURCES})
target_include_directories(grainpress_engine
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(grainpress_engine PRIVATE
  GP_VERSION="${PROJECT_VERSION}" GP_GIT_REVISION="${GP_GIT_REVISION}"
  GP_BUILD_TYPE="${CMAKE_BUILD_TYPE}" ${HDF5_DEFINITIONS})
target_include_directories(grainpress_engine PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(grainpress_engine PUBLIC GSL::gsl OpenMP::OpenMP_C ${HDF5_C_LIBRARIES} m)

# The force loop's block kernel (contact.h gp_contact_block) vectorises only
# when sqrt need not set errno and the cap's select may be if-converted.
# Neither changes a result: sqrt never sees a negative here, and no code
# reads FP exception flags (docs/performance.md).
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/model/forces.c PROPERTIES
    COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
endif()
