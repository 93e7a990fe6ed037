#!/usr/bin/env bash
# The main job: fluentgrasp-service and the simulated robot started on this machine
# (localhost-only DDS profile, their own domain id). The client describes the paper's scenario,
# then for each basket placement a robot-sim is started in that scene, and `fluentgrasp execute`
# takes the robot's state and camera cloud, asks the service for the reach to a grasp chosen
# from the basket's task map (built on first use, cached in ~/.cache/fluentgrasp/taskmaps), sends
# the plan to the robot and prints the robot's report: grasped, lifted, collisions, clearance,
# force closure. Everything is stopped and its shared memory cleaned at the end.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$top/build/bin"
profile="$top/deploy/profiles/localhost.xml"
domain=${FG_DOMAIN_ID:-$(( 100 + $$ % 100 ))}
# FG_DEMO_SPEED=1 executes in real time; the default runs the robot 4 times faster.
speed=${FG_DEMO_SPEED:-4}

"$bin/fluentgrasp-service" --domain "$domain" --profile "$profile" &
service=$!
robot=
stop_robot() {
  if [ -n "$robot" ]; then
    kill "$robot" 2>/dev/null || true
    wait "$robot" 2>/dev/null || true
    robot=
  fi
}
cleanup() {
  stop_robot
  kill "$service" 2>/dev/null || true
  wait "$service" 2>/dev/null || true
  command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
}
trap cleanup EXIT

"$bin/fluentgrasp" models --scenario paper-basket --placement near
# The basket's task map: sampled grasps scored by force closure, clustered (or found in the store).
"$bin/fluentgrasp" taskmap build --object basket
grasped=0
for placement in near far left; do
  echo "== paper-basket, basket $placement: robot-sim, plan from its camera cloud, execute"
  "$bin/fluentgrasp-robot-sim" --domain "$domain" --profile "$profile" \
      --placement "$placement" --speed "$speed" > /dev/null &
  robot=$!
  status=0
  "$bin/fluentgrasp" execute --scenario paper-basket --placement "$placement" \
      --domain "$domain" --profile "$profile" --use-cloud --wait 30 || status=$?
  stop_robot
  [ "$status" -eq 0 ] && grasped=$((grasped + 1))
done
echo "== grasped and lifted at $grasped of 3 placements"
if [ "$grasped" -eq 0 ]; then
  echo "demo: no placement was grasped" >&2
  exit 1
fi
