#include "camera_cloud.h"

#include <chrono>
#include <cstring>
#include <vector>

namespace fg::robot_sim {

void Stamp(std_msgs::msg::Header* header, const std::string& frame_id) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  header->stamp().sec(static_cast<int32_t>(ns / 1000000000));
  header->stamp().nanosec(static_cast<uint32_t>(ns % 1000000000));
  header->frame_id(frame_id);
}

void CloudToWire(const perception::PointCloud& cloud, const std::string& frame_id,
                 sensor_msgs::msg::PointCloud2* w) {
  Stamp(&w->header(), frame_id);
  w->height(static_cast<uint32_t>(cloud.height));
  w->width(static_cast<uint32_t>(cloud.width));
  std::vector<sensor_msgs::msg::PointField> fields(3);
  const char* names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    fields[i].name(names[i]);
    fields[i].offset(static_cast<uint32_t>(4 * i));
    fields[i].datatype(sensor_msgs::msg::PointField_Constants::FLOAT32);
    fields[i].count(1);
  }
  w->fields(std::move(fields));
  w->is_bigendian(false);
  w->point_step(12);
  w->row_step(12 * static_cast<uint32_t>(cloud.width));
  std::vector<uint8_t>& data = w->data();
  data.resize(static_cast<size_t>(12) * cloud.points.size());
  bool dense = true;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    std::memcpy(data.data() + 12 * i, cloud.points[i].data(), 12);
    dense = dense && cloud.points[i].allFinite();
  }
  w->is_dense(dense);
}

}  // namespace fg::robot_sim
