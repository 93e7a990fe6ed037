# fg::planning — controller, rollout, costs, optimizer, end-state comfort, task maps (grasp
# quality, clustering, store) and their costs; the DDS server comes with the service issue.
find_package(Qhull REQUIRED)

add_library(fg_planning
  src/planning/attractor.cc
  src/planning/controller.cc
  src/planning/cost.cc
  src/planning/rollout.cc
  src/planning/cost_helper.cc
  src/planning/planner.cc
  src/planning/comfort.cc
  src/planning/task_map_cost.cc
  src/planning/grasp_quality.cc
  src/planning/clustering.cc
  src/planning/task_map.cc
  src/planning/grasp_sampler.cc
  src/planning/task_map_builder.cc
  src/planning/grasp_planner.cc
)
add_library(fg::planning ALIAS fg_planning)
set_target_properties(fg_planning PROPERTIES EXPORT_NAME planning OUTPUT_NAME fluentgrasp_planning)
target_compile_features(fg_planning PUBLIC cxx_std_17)
target_include_directories(fg_planning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fg_planning PUBLIC fg::models PRIVATE Qhull::qhullcpp Qhull::qhull_r)
install(TARGETS fg_planning EXPORT fluentgraspTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/fg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

include(${CMAKE_CURRENT_LIST_DIR}/service.cmake)
