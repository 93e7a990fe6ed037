# The evaluation against a sampling-based pipeline (issue 7): our grasp planner and an
# IK-filtered grasp list planned to with OMPL's RRTConnect + shortcutting, in one binary.
find_package(ompl REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(evaluation_bench evaluation_bench.cc)
target_include_directories(evaluation_bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(evaluation_bench PRIVATE fg::planning benchmark::benchmark
                      nlohmann_json::nlohmann_json ${OMPL_LIBRARIES})
target_compile_features(evaluation_bench PRIVATE cxx_std_17)
set_target_properties(evaluation_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
