#!/usr/bin/env bash
# The main job, as far as the project has grown: load the paper's scenario (humanoid, table,
# basket), describe it, and plan the reach to the basket's top bar in-process. The full demo
# (service + simulated robot + client over DDS) replaces this with the service issue.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$top/build/bin"
"$bin/fluentgrasp" models --scenario paper-basket --placement near
"$bin/fluentgrasp" plan --scenario paper-basket --placement near
