#!/usr/bin/env bash
# The main job: the whole system on this machine. `fluentgrasp models` describes the paper's
# scenario; `fluentgrasp taskmap build` builds (or finds in ~/.cache/fluentgrasp/taskmaps) the
# basket's task map; `fluentgrasp demo` starts fluentgrasp-service (localhost-only DDS profile,
# its own domain id) and, for each basket placement, a fluentgrasp-robot-sim in that scene, and
# runs `fluentgrasp execute`: the robot's state and camera cloud → the service (perception, a
# grasp chosen from the task map with the motion) → the attractors executed by the robot → its
# report (grasped and lifted, collisions, clearance, force closure). Everything is stopped and
# its shared memory cleaned at the end; the demo fails unless every placement was grasped.
# Then a robot given by its description file (deploy/robots/arm7.json: URDF, hand, camera,
# clearances) instead of a scenario: its camera's cloud of a box on a table is perceived, the
# box's task map built for its signature, and the grasp planned.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$top/build/bin"
# FG_DEMO_SPEED=1 executes in real time; the default runs the robot 4 times faster.
speed=${FG_DEMO_SPEED:-4}

"$bin/fluentgrasp" models --scenario paper-basket --placement near
"$bin/fluentgrasp" taskmap build --object basket
domain_args=()
[ -n "${FG_DOMAIN_ID:-}" ] && domain_args=(--domain "$FG_DOMAIN_ID")
"$bin/fluentgrasp" demo --placements near,far,left --speed "$speed" \
    --profile "$top/deploy/profiles/localhost.xml" "${domain_args[@]}"

echo "== a robot of your own: deploy/robots/arm7.json, planning from its camera's cloud of a box"
cloud=$(mktemp --suffix=.pcd)
trap 'rm -f "$cloud"' EXIT
"$bin/fluentgrasp-robot-sim" --scenario arm7-box --placement near --save-cloud "$cloud" >/dev/null
"$bin/fluentgrasp" plan --local --robot "$top/deploy/robots/arm7.json" --cloud "$cloud" --hint 0.52,-0.05,0.7 --no-progress \
    --time-budget 60  # (the box's task map is built on first use: a few seconds)
