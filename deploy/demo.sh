#!/usr/bin/env bash
# The main job, as far as the project has grown: fluentgrasp-service started on this machine
# (localhost-only DDS profile, its own domain id), the client describes the paper's scenario
# and asks the service for the reach to the basket's top bar at each placement; the service is
# stopped and its shared memory cleaned at the end. The simulated robot joins with the
# service issue's remaining work.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$top/build/bin"
profile="$top/deploy/profiles/localhost.xml"
domain=${FG_DOMAIN_ID:-$(( 100 + $$ % 100 ))}

"$bin/fluentgrasp-service" --domain "$domain" --profile "$profile" &
service=$!
cleanup() {
  kill "$service" 2>/dev/null || true
  wait "$service" 2>/dev/null || true
  command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
}
trap cleanup EXIT

"$bin/fluentgrasp" models --scenario paper-basket --placement near
# near must reach its target; at far and left the fixed top-bar target is reported as it
# comes (the task maps choose another handle there, see the issues), not failed on.
"$bin/fluentgrasp" plan --scenario paper-basket --placement near \
    --domain "$domain" --profile "$profile" --no-progress
for placement in far left; do
  "$bin/fluentgrasp" plan --scenario paper-basket --placement "$placement" \
      --domain "$domain" --profile "$profile" --no-progress || true
done
