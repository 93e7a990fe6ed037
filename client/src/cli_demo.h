#pragma once
// `fluentgrasp demo`: the whole system on this machine — fluentgrasp-service and, per basket
// placement, a fluentgrasp-robot-sim, started from this executable's directory on a DDS domain
// of their own with the localhost-only profile; `execute` from the robot's camera cloud; all
// stopped and the shared memory cleaned at the end.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace fg::cli {

struct DemoCommand {
  std::vector<std::string> placements = {"near", "far", "left"};
  int domain = -1;         // -1: 100 + pid % 100
  std::string profile;     // "": the repository's deploy/profiles/localhost.xml
  double speed = 4.0;      // the robot's speed-up over real time (0: as fast as it can)
  bool json = false;
};
void AddDemoCommand(CLI::App* app, DemoCommand* options);
int RunDemo(const DemoCommand& options);

}  // namespace fg::cli
