# fg::client — the C++ client API of fluentgrasp-service. Included from client/CMakeLists.txt;
# paths are relative to this file. Needs the fg::idl target (idl/).
find_package(Threads REQUIRED)

set(FG_CLIENT_DIR ${CMAKE_CURRENT_LIST_DIR})

add_library(fg_client
  ${FG_CLIENT_DIR}/src/client/planning_client.cc
  ${FG_CLIENT_DIR}/src/client/robot_client.cc
  ${FG_CLIENT_DIR}/src/client/translation.cc
)
add_library(fg::client ALIAS fg_client)
set_target_properties(fg_client PROPERTIES EXPORT_NAME client OUTPUT_NAME fluentgrasp_client)
target_compile_features(fg_client PUBLIC cxx_std_17)
target_include_directories(fg_client PUBLIC
  $<BUILD_INTERFACE:${FG_CLIENT_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Eigen is in the public header; the wire types and Fast DDS are not. fg::models only for
# fg/models/error.h (InputError, FG_DEMAND).
target_link_libraries(fg_client
  PUBLIC Eigen3::Eigen
  PRIVATE fg::idl fg::models Threads::Threads)

install(TARGETS fg_client EXPORT fluentgraspTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${FG_CLIENT_DIR}/include/fg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
