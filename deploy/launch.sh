#!/usr/bin/env bash
# Launches the whole system on this machine for use (not a one-shot demo): fluentgrasp-service
# with deploy/fluentgrasp-service.toml and a fluentgrasp-robot-sim, in the background, with
# their logs and process ids in $FG_RUN_DIR (default /tmp/fluentgrasp-run).
#   bash deploy/launch.sh start [placement]   # near (default), far or left
#   bash deploy/launch.sh status               # fluentgrasp status on the same domain
#   bash deploy/launch.sh stop
# Then, e.g.: build/bin/fluentgrasp execute --domain $FG_DOMAIN_ID --profile deploy/profiles/localhost.xml --placement near
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$top/build/bin"
run=${FG_RUN_DIR:-/tmp/fluentgrasp-run}
domain=${FG_DOMAIN_ID:-0}
profile="$top/deploy/profiles/localhost.xml"
mkdir -p "$run"

running() { [ -f "$run/$1.pid" ] && kill -0 "$(cat "$run/$1.pid")" 2>/dev/null; }

start() {
  local placement=${1:-near}
  if running service; then
    echo "fluentgrasp-service already running (pid $(cat "$run/service.pid"))"
  else
    (cd "$top" && exec "$bin/fluentgrasp-service" --config "$top/deploy/fluentgrasp-service.toml" \
        --domain "$domain" --profile "$profile" \
        --taskmap-dir "${FLUENTGRASP_TASKMAP_DIR:-$HOME/.cache/fluentgrasp/taskmaps}") \
        > "$run/service.log" 2>&1 &
    echo $! > "$run/service.pid"
    echo "fluentgrasp-service started (pid $!, domain $domain, log $run/service.log)"
  fi
  if running robot; then
    echo "fluentgrasp-robot-sim already running (pid $(cat "$run/robot.pid"))"
  else
    "$bin/fluentgrasp-robot-sim" --domain "$domain" --profile "$profile" --placement "$placement" \
        > "$run/robot.log" 2>&1 &
    echo $! > "$run/robot.pid"
    echo "fluentgrasp-robot-sim started (pid $!, basket $placement, log $run/robot.log)"
  fi
}

stop() {
  for name in robot service; do
    if running "$name"; then
      kill "$(cat "$run/$name.pid")" 2>/dev/null || true
      for _ in $(seq 50); do running "$name" || break; sleep 0.1; done
      echo "stopped $name"
    fi
    rm -f "$run/$name.pid"
  done
  command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
}

case "${1:-}" in
  start) start "${2:-near}" ;;
  stop) stop ;;
  status) "$bin/fluentgrasp" status --domain "$domain" --profile "$profile" ;;
  *) echo "usage: $0 start [near|far|left] | status | stop" >&2; exit 2 ;;
esac
