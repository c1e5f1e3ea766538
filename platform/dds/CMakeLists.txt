# Cyclone DDS edge (issue 9): the ROS 2-compatible message types, compiled from platform/dds/idl
# by Cyclone's idlc at build time, and the C++ layer over Cyclone's C API.
#   gendp_dds       participants, typed readers / writers with per-stream QoS, message
#                   conversion and validation, view synchronisation, the arm watchdog, the
#                   arm interface and the arm / policy sides of the bridge (links platform).
#   gendp_dds_twin  the twin (sim_bullet) as an arm + camera implementation (GENDP_WITH_BULLET).
find_package(CycloneDDS REQUIRED)
# idlc emits C (designated initialisers, compound literals).
enable_language(C)

set(GENDP_DDS_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/idl)
file(GLOB_RECURSE GENDP_DDS_IDL CONFIGURE_DEPENDS ${GENDP_DDS_IDL_DIR}/*.idl)
idlc_generate(TARGET gendp_dds_types FILES ${GENDP_DDS_IDL} BASE_DIR ${GENDP_DDS_IDL_DIR}
              INCLUDES ${GENDP_DDS_IDL_DIR} DEFAULT_EXTENSIBILITY final)

# The generated C files are compiled into gendp_dds only (idlc_generate's INTERFACE target
# would have every consumer compile them again).
get_target_property(GENDP_DDS_GENERATED gendp_dds_types INTERFACE_SOURCES)
set_source_files_properties(${GENDP_DDS_GENERATED} PROPERTIES COMPILE_OPTIONS "-w")

file(GLOB GENDP_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gendp_dds STATIC ${GENDP_DDS_SOURCES} ${GENDP_DDS_GENERATED})
add_dependencies(gendp_dds gendp_dds_types_generate)
target_link_libraries(gendp_dds PUBLIC gendp_platform CycloneDDS::ddsc)
# Generated headers are included as "sensor_msgs/msg/Image.h" etc.
target_include_directories(gendp_dds SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

if(GENDP_WITH_BULLET)
  file(GLOB GENDP_DDS_TWIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/twin/*.cpp)
  add_library(gendp_dds_twin STATIC ${GENDP_DDS_TWIN_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/README.md)
  set_target_properties(gendp_dds_twin PROPERTIES LINKER_LANGUAGE CXX)
  target_link_libraries(gendp_dds_twin PUBLIC gendp_dds gendp_sim_bullet)
endif()
