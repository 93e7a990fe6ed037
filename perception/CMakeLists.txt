# fg::perception — point cloud → support plane, object clusters, volume estimates and the
# obstacle OctoMap; the simulated depth camera. PCL is private to this library and compiled in
# two sources only (cloud_io.cc, pcl_steps.cc); OctoMap appears in the public headers only as a
# forward-declared octomap::OcTree. nanoflann (header-only) answers the k-d tree queries.

# Debian's VTK 9.1 (found by PCL's io component) declares VTK::mpi, whose link interface names
# MPI::MPI_C; FindMPI defines that target only with the C language enabled.
enable_language(C)
find_package(PCL 1.13 REQUIRED COMPONENTS
  common io filters segmentation sample_consensus search kdtree features surface)
find_library(QHULL_R_LIBRARY NAMES qhull_r REQUIRED)  # PCL's convex hull, likewise
find_package(octomap REQUIRED)
find_package(nanoflann REQUIRED)

add_library(fg_perception
  src/point_cloud.cc
  src/cloud_io.cc
  src/pcl_steps.cc
  src/voxel_grid.cc
  src/neighbors.cc
  src/object_estimate.cc
  src/signature.cc
  src/perceive.cc
  src/depth_camera.cc
)
add_library(fg::perception ALIAS fg_perception)
set_target_properties(fg_perception PROPERTIES EXPORT_NAME perception
  OUTPUT_NAME fluentgrasp_perception)
target_compile_features(fg_perception PUBLIC cxx_std_17)
target_include_directories(fg_perception PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(fg_perception SYSTEM PRIVATE
  ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(fg_perception PRIVATE ${PCL_DEFINITIONS})
# Only PCL's common and io libraries (cloud_io.cc), not ${PCL_LIBRARIES} (which adds VTK, Qt
# and OpenNI for PCL's visualization and grabbers): the algorithms are compiled from PCL's
# templates in pcl_steps.cc (PCL_NO_PRECOMPILE there), so its precompiled algorithm libraries
# are not loaded by every process. nanoflann is header-only: build interface only, so the
# exported (static) library does not ask consumers for its target.
target_link_libraries(fg_perception
  PUBLIC fg::models Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:nanoflann::nanoflann>
          ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES} FLANN::FLANN ${QHULL_R_LIBRARY}
          ${OCTOMAP_LIBRARIES})

install(TARGETS fg_perception EXPORT fluentgraspTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/fg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
