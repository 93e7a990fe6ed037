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

# Running: the pid file names a live process that is ours (a stale file may name another's).
running() {
  local pid
  [ -f "$run/$1.pid" ] || return 1
  pid=$(cat "$run/$1.pid")
  kill -0 "$pid" 2>/dev/null && tr '\0' ' ' < "/proc/$pid/cmdline" 2>/dev/null | grep -q "fluentgrasp-$2"
}

# After starting: still running a moment later, or its log's last lines and a failure.
check_started() {
  local name=$1 what=$2
  sleep 1
  if ! running "$name" "$what"; then
    echo "fluentgrasp-$what did not stay up; the end of $run/$name.log:" >&2
    tail -n 5 "$run/$name.log" >&2
    rm -f "$run/$name.pid"
    return 1
  fi
}

start() {
  local placement=${1:-near}
  if running service service; then
    echo "fluentgrasp-service already running (pid $(cat "$run/service.pid"))"
  else
    # The task-map store the CLI uses too (its default: $FLUENTGRASP_TASKMAP_DIR, else
    # $XDG_CACHE_HOME/fluentgrasp/taskmaps, else ~/.cache/fluentgrasp/taskmaps), not the
    # configuration's system directory.
    local store=${FLUENTGRASP_TASKMAP_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/fluentgrasp/taskmaps}
    (cd "$top" && exec "$bin/fluentgrasp-service" --config "$top/deploy/fluentgrasp-service.toml" \
        --domain "$domain" --profile "$profile" --taskmap-dir "$store") \
        > "$run/service.log" 2>&1 &
    echo $! > "$run/service.pid"
    check_started service service || exit 1
    echo "fluentgrasp-service started (pid $(cat "$run/service.pid"), domain $domain, log $run/service.log)"
  fi
  if running robot robot-sim; then
    echo "fluentgrasp-robot-sim already running (pid $(cat "$run/robot.pid"))"
  else
    "$bin/fluentgrasp-robot-sim" --domain "$domain" --profile "$profile" --placement "$placement" \
        > "$run/robot.log" 2>&1 &
    echo $! > "$run/robot.pid"
    check_started robot robot-sim || exit 1
    echo "fluentgrasp-robot-sim started (pid $(cat "$run/robot.pid"), basket $placement, log $run/robot.log)"
  fi
}

stop() {
  for pair in robot:robot-sim service:service; do
    local name=${pair%%:*} what=${pair#*:}
    if running "$name" "$what"; then
      kill "$(cat "$run/$name.pid")" 2>/dev/null || true
      for _ in $(seq 50); do running "$name" "$what" || break; sleep 0.1; done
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
