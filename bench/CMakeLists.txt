# Google Benchmark binaries; peer baselines run in the same binary and the same run.
include(${PROJECT_SOURCE_DIR}/cmake/KdlBaseline.cmake)

add_executable(kinematics_bench kinematics_bench.cc)
target_link_libraries(kinematics_bench PRIVATE fg::models benchmark::benchmark fg_kdl_baseline)
set_target_properties(kinematics_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(planning_bench planning_bench.cc)
target_link_libraries(planning_bench PRIVATE fg::planning benchmark::benchmark)
set_target_properties(planning_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(perception_bench perception_bench.cc)
target_link_libraries(perception_bench PRIVATE fg::perception benchmark::benchmark)
set_target_properties(perception_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

include(${CMAKE_CURRENT_LIST_DIR}/dds.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/evaluation.cmake)
