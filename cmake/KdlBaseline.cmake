# Orocos KDL and kdl_parser as the peer baseline of the kinematics tests and benchmarks.
# kdl_parser's own CMake package drags in ROS 2's ament tooling (and its Python modules), so
# the library and headers are found directly and wrapped in one imported target.
find_package(orocos_kdl REQUIRED)
find_library(FG_KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_path(FG_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
if(NOT TARGET fg_kdl_baseline)
  add_library(fg_kdl_baseline INTERFACE)
  target_include_directories(fg_kdl_baseline INTERFACE ${orocos_kdl_INCLUDE_DIRS}
    ${FG_KDL_PARSER_INCLUDE_DIR})
  target_link_libraries(fg_kdl_baseline INTERFACE ${FG_KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
endif()
