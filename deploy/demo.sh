#!/usr/bin/env bash
# The main job, as far as the project has grown: load the paper's scenario (humanoid, table,
# basket) at each placement and describe what was loaded. Later stages replace this with the
# planner, and then with the full service + robot-sim + client demo.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$top/build/bin"
for placement in near far left; do
  "$bin/fluentgrasp" models --scenario paper-basket --placement "$placement"
done
