# Unit tests per module (one <unit>_test.cc per unit, each its own CTest entry), gradient
# checks and multi-process integration tests.
include(GoogleTest)

# fg_add_test(NAME SOURCE LIBS...): one GoogleTest binary registered as one CTest entry.
function(fg_add_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FG_TESTS_DATA_DIR="${FG_TESTS_DATA_DIR}" FG_SHARED_DATA_DIR="${FG_SHARED_DATA_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

fg_add_test(kinematics_test models/kinematics_test.cc fg::models)
fg_add_test(task_jacobian_test models/task_jacobian_test.cc fg::models)
fg_add_test(urdf_loader_test models/urdf_loader_test.cc fg::models)
fg_add_test(scenario_test models/scenario_test.cc fg::models)
fg_add_test(robot_description_test models/robot_description_test.cc fg::models)
target_compile_definitions(robot_description_test PRIVATE FG_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/deploy/robots")
find_package(octomap REQUIRED)
fg_add_test(collision_test models/collision_test.cc fg::models ${OCTOMAP_LIBRARIES})
target_include_directories(collision_test PRIVATE ${OCTOMAP_INCLUDE_DIRS})

include(${PROJECT_SOURCE_DIR}/cmake/KdlBaseline.cmake)
fg_add_test(kdl_comparison_test models/kdl_comparison_test.cc fg::models fg_kdl_baseline)

fg_add_test(task_derivatives_test models/task_derivatives_test.cc fg::models)
fg_add_test(attractor_test planning/attractor_test.cc fg::planning)
fg_add_test(controller_test planning/controller_test.cc fg::planning)
fg_add_test(rollout_gradient_test planning/rollout_gradient_test.cc fg::planning)
fg_add_test(planner_test planning/planner_test.cc fg::planning)
fg_add_test(comfort_test planning/comfort_test.cc fg::planning)
fg_add_test(task_map_cost_test planning/task_map_cost_test.cc fg::planning)
fg_add_test(grasp_quality_test planning/grasp_quality_test.cc fg::planning)
fg_add_test(clustering_test planning/clustering_test.cc fg::planning)
fg_add_test(task_map_store_test planning/task_map_store_test.cc fg::planning)
fg_add_test(grasp_sampler_test planning/grasp_sampler_test.cc fg::planning)
fg_add_test(grasp_planner_test planning/grasp_planner_test.cc fg::planning)
fg_add_test(arm7_test planning/arm7_test.cc fg::planning)

fg_add_test(point_cloud_test perception/point_cloud_test.cc fg::perception)
fg_add_test(object_estimate_test perception/object_estimate_test.cc fg::perception)
fg_add_test(signature_test perception/signature_test.cc fg::perception)
fg_add_test(depth_camera_test perception/depth_camera_test.cc fg::perception)
fg_add_test(perceive_test perception/perceive_test.cc fg::perception)
fg_add_test(kinect_scene_test perception/kinect_scene_test.cc fg::perception)

include(${CMAKE_CURRENT_LIST_DIR}/service/tests.cmake)
