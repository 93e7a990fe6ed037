#pragma once
// The robot-sim's wire adapter for its camera and stamps: a rendered organized cloud as a ROS 2
// sensor_msgs/PointCloud2 (what a depth camera driver publishes). Shared with dds_bench, which
// measures this very path.

#include <string>

#include "fg/idl/sensor_msgs.h"
#include "fg/perception/point_cloud.h"

namespace fg::robot_sim {

/// The header's stamp from the system clock, and its frame.
void Stamp(std_msgs::msg::Header* header, const std::string& frame_id);

/// x, y, z FLOAT32 at offsets 0, 4, 8, 12 bytes a point, little-endian, the cloud's width and
/// height (organized), NaN where there is no return; is_dense if every point is finite.
void CloudToWire(const perception::PointCloud& cloud, const std::string& frame_id,
                 sensor_msgs::msg::PointCloud2* wire);

}  // namespace fg::robot_sim
