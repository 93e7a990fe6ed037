#pragma once
// Fast DDS's own log (XML profile errors, transport warnings) to stderr: its default consumer
// writes to stdout, where the executables' --json output goes.

#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <memory>

namespace fg::cli {

inline void LogDdsToStderr() {
  namespace dds = eprosima::fastdds::dds;
  auto consumer = std::make_unique<dds::StdoutErrConsumer>();
  consumer->stderr_threshold(dds::Log::Kind::Info);  // every kind
  dds::Log::ClearConsumers();
  dds::Log::RegisterConsumer(std::move(consumer));
}

}  // namespace fg::cli
