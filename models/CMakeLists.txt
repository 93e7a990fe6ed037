# fg::models — URDF loading, kinematic tree, forward kinematics, Jacobians, task elements and
# the collision model. FCL, urdfdom and assimp stay private to this library.
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_package(octomap REQUIRED)
find_package(console_bridge REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(fg_models
  src/error.cc
  src/kinematic_model.cc
  src/kinematics.cc
  src/task.cc
  src/task_derivatives.cc
  src/urdf_loader.cc
  src/collision.cc
  src/scenario.cc
  src/robot_description.cc
)
add_library(fg::models ALIAS fg_models)
set_target_properties(fg_models PROPERTIES EXPORT_NAME models OUTPUT_NAME fluentgrasp_models)
target_compile_features(fg_models PUBLIC cxx_std_17)
target_include_directories(fg_models PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(fg_models PRIVATE ${urdfdom_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(fg_models
  PUBLIC Eigen3::Eigen
  PRIVATE ${urdfdom_LIBRARIES} tinyxml2::tinyxml2 assimp::assimp fcl ${OCTOMAP_LIBRARIES}
          ${console_bridge_LIBRARIES} nlohmann_json::nlohmann_json)
# The source tree's models, else (an installed build, the source gone) the installed copy.
target_compile_definitions(fg_models PRIVATE FG_MODELS_DIR="${FG_MODELS_DIR}"
  FG_INSTALLED_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fluentgrasp/models")

install(TARGETS fg_models EXPORT fluentgraspTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/fg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY urdf meshes DESTINATION ${CMAKE_INSTALL_DATADIR}/fluentgrasp/models OPTIONAL)
