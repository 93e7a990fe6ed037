# fluentgrasp-robot-sim — the simulated robot. Included from client/CMakeLists.txt; paths are
# relative to this file. It runs the planner's own controller (fg::planning), renders its camera
# with fg::perception's depth camera, and speaks the wire types (fg::idl) in robot_sim.cc only.
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

set(FG_ROBOT_SIM_DIR ${CMAKE_CURRENT_LIST_DIR}/src/robot_sim)
add_executable(fluentgrasp-robot-sim
  ${FG_ROBOT_SIM_DIR}/camera_cloud.cc
  ${FG_ROBOT_SIM_DIR}/executor.cc
  ${FG_ROBOT_SIM_DIR}/robot_sim.cc
  ${FG_ROBOT_SIM_DIR}/robot_sim_main.cc
)
target_link_libraries(fluentgrasp-robot-sim PRIVATE fg::planning fg::perception fg::models fg::idl
  nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
target_compile_features(fluentgrasp-robot-sim PRIVATE cxx_std_17)
install(TARGETS fluentgrasp-robot-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `fluentgrasp execute`, the robot's side of the CLI (fg::client's RobotClient).
target_sources(fluentgrasp PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/cli_execute.cc ${CMAKE_CURRENT_LIST_DIR}/src/cli_demo.cc)
# `fluentgrasp demo` uses the repository's localhost-only profile unless given another.
target_compile_definitions(fluentgrasp PRIVATE
  FG_LOCALHOST_PROFILE="${CMAKE_CURRENT_LIST_DIR}/../deploy/profiles/localhost.xml")
