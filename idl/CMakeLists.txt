# fg::idl — the wire types. fastddsgen runs at build time on the IDL files below and writes
# into the build tree; the generated classes, the wire contract (topic names, QoS, status
# names) and nothing else live in this target. Only the DDS adapters of fg::service and
# fg::client link it, PRIVATE, so no generated type reaches a public header.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FG_FASTDDSGEN fastddsgen REQUIRED)

# In include order: each file's includes come before it.
set(FG_IDL_NAMES builtin_interfaces std_msgs sensor_msgs fluentgrasp)

set(FG_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated/fg/idl)
set(FG_IDL_TMP ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen_tmp)
set(FG_IDL_SOURCES)
set(FG_IDL_GENERATED)
foreach(name IN LISTS FG_IDL_NAMES)
  list(APPEND FG_IDL_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  list(APPEND FG_IDL_GENERATED
    ${FG_IDL_OUT}/${name}.h ${FG_IDL_OUT}/${name}.cxx
    ${FG_IDL_OUT}/${name}PubSubTypes.h ${FG_IDL_OUT}/${name}PubSubTypes.cxx)
endforeach()

# -typeros2: ROS 2 type names ("sensor_msgs::msg::dds_::PointCloud2_") for every type, so a
# ROS 2 camera's PointCloud2 topic can be read as is. -t: a private temporary directory, as
# other builds may run fastddsgen at the same time.
add_custom_command(
  OUTPUT ${FG_IDL_GENERATED}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FG_IDL_OUT} ${FG_IDL_TMP}
  COMMAND ${FG_FASTDDSGEN} -typeros2 -replace -d ${FG_IDL_OUT} -t ${FG_IDL_TMP}
          -I ${CMAKE_CURRENT_SOURCE_DIR} ${FG_IDL_SOURCES}
  DEPENDS ${FG_IDL_SOURCES}
  COMMENT "fastddsgen: generating the wire types from ${FG_IDL_NAMES}"
  VERBATIM)

set(FG_IDL_GENERATED_CXX ${FG_IDL_GENERATED})
list(FILTER FG_IDL_GENERATED_CXX INCLUDE REGEX "\\.cxx$")
# The generated code is not ours to clean up.
set_source_files_properties(${FG_IDL_GENERATED_CXX} PROPERTIES COMPILE_OPTIONS "-w")

add_library(fg_idl
  ${FG_IDL_GENERATED}
  src/wire.cc
)
add_library(fg::idl ALIAS fg_idl)
set_target_properties(fg_idl PROPERTIES EXPORT_NAME idl OUTPUT_NAME fluentgrasp_idl)
target_compile_features(fg_idl PUBLIC cxx_std_17)
# Build-tree only: the generated headers are for the adapters in this build, never installed.
target_include_directories(fg_idl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(fg_idl PUBLIC fastrtps fastcdr PRIVATE fg::models)

install(TARGETS fg_idl EXPORT fluentgraspTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${FG_IDL_SOURCES} DESTINATION ${CMAKE_INSTALL_DATADIR}/fluentgrasp/idl)
