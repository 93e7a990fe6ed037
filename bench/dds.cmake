# dds_bench: fg::client → fluentgrasp-service next to raw Fast DDS of the same samples, in one
# binary and one run. Included from bench/CMakeLists.txt; paths are relative to this file.
# The raw baseline builds its samples with the service's and the client's own adapters, so it
# reaches into their private headers (service/src, client/src).
# The robot-sim's camera adapter is compiled in: the camera benchmark measures that very path.
add_executable(dds_bench ${CMAKE_CURRENT_LIST_DIR}/dds_bench.cc
  ${CMAKE_CURRENT_LIST_DIR}/../client/src/robot_sim/camera_cloud.cc)
target_include_directories(dds_bench PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/../service/src ${CMAKE_CURRENT_LIST_DIR}/../client/src)
target_link_libraries(dds_bench PRIVATE fg::service fg::client fg::planning fg::perception fg::models fg::idl
  benchmark::benchmark)
target_compile_features(dds_bench PRIVATE cxx_std_17)
target_compile_definitions(dds_bench PRIVATE
  FG_SERVICE_BINARY="$<TARGET_FILE:fluentgrasp-service>"
  FG_LOCALHOST_PROFILE="${CMAKE_CURRENT_LIST_DIR}/../deploy/profiles/localhost.xml")
add_dependencies(dds_bench fluentgrasp-service)
set_target_properties(dds_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
