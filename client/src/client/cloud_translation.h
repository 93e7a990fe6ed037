#pragma once
// The client's adapter for camera clouds: a sensor_msgs/PointCloud2 sample into the client's
// PointCloud, byte for byte (RobotClient's camera reader; dds_bench measures it).

#include "fg/client/planning_client.h"
#include "fg/idl/sensor_msgs.h"

namespace fg::client {

/// Moves the sample's data out of `wire` (a camera cloud is megabytes); copies the rest.
PointCloud CloudFromWire(sensor_msgs::msg::PointCloud2* wire);

}  // namespace fg::client
