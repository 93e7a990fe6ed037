# fg::client — the C++ client API, the `fluentgrasp` CLI and `fluentgrasp-robot-sim`.
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
include(${CMAKE_CURRENT_LIST_DIR}/client_lib.cmake)

add_executable(fluentgrasp src/cli_main.cc src/cli_models.cc src/cli_plan.cc src/cli_cancel.cc src/cli_local.cc
               src/cli_perceive.cc src/cli_taskmap.cc src/cli_status.cc)
# --local plans through the service's pipeline in process (fg::service, the wire types of fg::idl).
target_link_libraries(fluentgrasp PRIVATE fg::client fg::service fg::idl fg::planning fg::perception fg::models
                      nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_features(fluentgrasp PRIVATE cxx_std_17)
install(TARGETS fluentgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

include(${CMAKE_CURRENT_LIST_DIR}/robot_sim.cmake)
