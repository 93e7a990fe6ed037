# fg::service — the DDS server library and the fluentgrasp-service executable.
# Included from service/CMakeLists.txt after fg_planning is defined; paths are relative to
# this file, so it can be included from anywhere. Needs the fg::idl target (idl/).
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

set(FG_SERVICE_DIR ${CMAKE_CURRENT_LIST_DIR})

add_library(fg_service
  ${FG_SERVICE_DIR}/src/service/in_process.cc
  ${FG_SERVICE_DIR}/src/service/plan_job.cc
  ${FG_SERVICE_DIR}/src/service/planning_service.cc
  ${FG_SERVICE_DIR}/src/service/scene_cache.cc
  ${FG_SERVICE_DIR}/src/service/task_map_cache.cc
  ${FG_SERVICE_DIR}/src/service/translation.cc
  ${FG_SERVICE_DIR}/src/service/worker_pool.cc
)
add_library(fg::service ALIAS fg_service)
set_target_properties(fg_service PROPERTIES EXPORT_NAME service OUTPUT_NAME fluentgrasp_service)
target_compile_features(fg_service PUBLIC cxx_std_17)
target_include_directories(fg_service PUBLIC
  $<BUILD_INTERFACE:${FG_SERVICE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# planning_service.h holds no DDS, wire, planner or Eigen type; in_process.h takes the wire
# types (fg::idl, public for it); everything else is private.
find_package(octomap REQUIRED)
target_include_directories(fg_service SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(fg_service PUBLIC fg::idl PRIVATE fg::planning fg::perception fg::models Threads::Threads
                      ${OCTOMAP_LIBRARIES})

add_executable(fluentgrasp-service ${FG_SERVICE_DIR}/src/service/service_main.cc)
target_link_libraries(fluentgrasp-service PRIVATE fg::service fg::models CLI11::CLI11)
target_compile_features(fluentgrasp-service PRIVATE cxx_std_17)

install(TARGETS fg_service EXPORT fluentgraspTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS fluentgrasp-service RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
