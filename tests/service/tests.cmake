# Multi-process integration tests of fluentgrasp-service and fg::client. Included from
# tests/CMakeLists.txt (after find_package(GTest)); paths are relative to this file.
find_package(Threads REQUIRED)

add_executable(service_integration_test ${CMAKE_CURRENT_LIST_DIR}/service_integration_test.cc)
# Its own main(): registers the SHM clean-up environment, so no gtest_main.
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(service_integration_test PRIVATE fg::client fg::idl fg::perception fg::models GTest::gtest
                      nlohmann_json::nlohmann_json Threads::Threads)
target_compile_features(service_integration_test PRIVATE cxx_std_17)
target_compile_definitions(service_integration_test PRIVATE
  FG_SERVICE_BINARY="$<TARGET_FILE:fluentgrasp-service>"
  FG_CLI_BINARY="$<TARGET_FILE:fluentgrasp>"
  FG_ROBOT_SIM_BINARY="$<TARGET_FILE:fluentgrasp-robot-sim>"
  FG_LOCALHOST_PROFILE="${CMAKE_CURRENT_LIST_DIR}/../../deploy/profiles/localhost.xml"
  FG_DEPLOY_DIR="${CMAKE_CURRENT_LIST_DIR}/../../deploy")
add_dependencies(service_integration_test fluentgrasp-service fluentgrasp fluentgrasp-robot-sim)
set_target_properties(service_integration_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_test(NAME service_integration_test COMMAND service_integration_test)
# Each run takes its DDS domain ids from its PID (FG_TEST_DOMAIN_ID overrides); RUN_SERIAL
# keeps the timing checks (the lost service within 2 s) away from a loaded parallel ctest.
set_tests_properties(service_integration_test PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE
  LABELS "integration;dds")

# The robot-sim's Executor alone (its source compiled in: it is part of the executable, not of
# a library).
fg_add_test(executor_test ${CMAKE_CURRENT_LIST_DIR}/../robot_sim/executor_test.cc fg::planning fg::models)
target_sources(executor_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../../client/src/robot_sim/executor.cc)
target_include_directories(executor_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../../client/src/robot_sim)

# The service's task-map cache alone (its source compiled in, as the executor's above).
fg_add_test(task_map_cache_test ${CMAKE_CURRENT_LIST_DIR}/task_map_cache_test.cc fg::planning fg::models)
target_sources(task_map_cache_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../../service/src/service/task_map_cache.cc)
target_include_directories(task_map_cache_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../../service/src/service)

# fluentgrasp-robot-sim with the service, fg::client's RobotClient and `fluentgrasp execute`.
add_executable(robot_sim_test ${CMAKE_CURRENT_LIST_DIR}/robot_sim_test.cc)
target_link_libraries(robot_sim_test PRIVATE fg::client fg::idl fg::planning GTest::gtest GTest::gtest_main
  nlohmann_json::nlohmann_json Threads::Threads)
target_compile_features(robot_sim_test PRIVATE cxx_std_17)
target_compile_definitions(robot_sim_test PRIVATE
  FG_SERVICE_BINARY="$<TARGET_FILE:fluentgrasp-service>"
  FG_ROBOT_SIM_BINARY="$<TARGET_FILE:fluentgrasp-robot-sim>"
  FG_CLI_BINARY="$<TARGET_FILE:fluentgrasp>"
  FG_LOCALHOST_PROFILE="${CMAKE_CURRENT_LIST_DIR}/../../deploy/profiles/localhost.xml"
  FG_ROBOTS_DIR="${CMAKE_CURRENT_LIST_DIR}/../../deploy/robots"
  FG_TESTS_DATA_DIR="${FG_TESTS_DATA_DIR}" FG_SHARED_DATA_DIR="${FG_SHARED_DATA_DIR}")
add_dependencies(robot_sim_test fluentgrasp-service fluentgrasp-robot-sim fluentgrasp)
set_target_properties(robot_sim_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_test(NAME robot_sim_test COMMAND robot_sim_test)
set_tests_properties(robot_sim_test PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS "integration;dds")

# The service's scene cache alone (its source compiled in).
fg_add_test(scene_cache_test ${CMAKE_CURRENT_LIST_DIR}/scene_cache_test.cc fg::planning fg::models)
target_sources(scene_cache_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../../service/src/service/scene_cache.cc)
target_include_directories(scene_cache_test PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../../service/src/service)
