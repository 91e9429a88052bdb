#!/usr/bin/env bash
# scripts/launch.sh SCENARIO [SEED]
# scripts/launch.sh --join ENDPOINT AGENTS
#
# Starts every process of one multi-process run by hand, each with `&`, as a user
# would from a shell: 1 world, 1 coordinator, one agent per vehicle. Leaves the same
# run directory as `cordon run SCENARIO` (runs/<name>-s<seed>/, or $CORDON_OUT; an
# earlier run there is kept unless CORDON_FORCE=1). Binaries come from $CORDON_BIN
# (default: target/release beside this script). The layout is read from
# `cordon check --json`; the deadlines are the same as `cordon run`'s
# (bus/src/deadlines.rs).
#
# Each host's share of a run over two hosts (docs/hosts.md), by hand:
#   host 1: CORDON_LISTEN=tcp/IP:PORT CORDON_REMOTE=ugv:19..37,uav:2 scripts/launch.sh SCENARIO [SEED]
#           also starts the home gateway and leaves out the agents of CORDON_REMOTE;
#   host 2: scripts/launch.sh --join tcp/IP:PORT ugv:19..37,uav:2
#           starts the away gateway (`cordon-gateway join`), waits for its `joined RUN
#           STRATEGY SCENARIO_FILE` line, then one agent per vehicle of AGENTS.
# (`cordon run --listen` and `cordon join` do the same for you.)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${CORDON_BIN:-$here/target/release}

# "ugv:19..37,uav:2" -> one "kind id" line per vehicle
expand() {
  local part kind ids a b i
  IFS=',' read -r -a parts <<<"$1"
  for part in "${parts[@]}"; do
    kind=${part%%:*}
    ids=${part#*:}
    case $kind in ugv | uav) ;; *) echo "error: $part: KIND:ID or KIND:A..B, KIND ugv or uav" >&2; exit 2 ;; esac
    a=${ids%%..*}
    b=${ids##*..}
    case "$a$b" in '' | *[!0-9]*) echo "error: $part: KIND:ID or KIND:A..B" >&2; exit 2 ;; esac
    for ((i = a; i <= b; i++)); do echo "$kind $i"; done
  done
}

if [ "${1:-}" = "--join" ]; then
  endpoint=${2:?usage: scripts/launch.sh --join ENDPOINT AGENTS}
  agents=${3:?usage: scripts/launch.sh --join ENDPOINT AGENTS}
  for b in cordon cordon-gateway cordon-agent; do
    [ -x "$bin/$b" ] || { echo "error: $bin/$b is missing: cargo build --release --workspace" >&2; exit 2; }
  done
  vehicles=$(expand "$agents")
  out=$(mktemp -d)
  pids=()
  cleanup() {
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
    rm -rf "$out"
  }
  trap cleanup EXIT INT TERM
  "$bin/cordon-gateway" join --connect "$endpoint" --agents "$agents" >"$out/gateway" &
  gateway=$!
  pids+=("$gateway")
  joined=
  while [ -z "$joined" ]; do
    joined=$(sed -n 's/^joined \(.*\)$/\1/p' "$out/gateway")
    if [ -z "$joined" ]; then
      kill -0 "$gateway" 2>/dev/null || { wait "$gateway" || exit $?; exit 1; }
      sleep 0.05
    fi
  done
  read -r run_id strategy scenario <<<"$joined"
  common=(--run-id "$run_id" --scenario "$scenario" --strategy "$strategy" --world-pid "$gateway")
  while read -r kind id; do
    "$bin/cordon-agent" "${common[@]}" --kind "$kind" --id "$id" &
    pids+=("$!")
  done <<<"$vehicles"
  status=0
  wait "$gateway" || status=$?
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
  rm -f "$scenario"
  # what iceoryx2 leaves once the run's processes are gone (`cordon join` removes it too)
  "$bin/cordon" clean >/dev/null 2>&1 || true
  [ "$status" -eq 0 ] && echo "launch.sh: gateway and $(wc -l <<<"$vehicles") agents done"
  exit "$status"
fi

scenario=${1:?usage: scripts/launch.sh SCENARIO [SEED]}
seed_args=()
[ $# -ge 2 ] && seed_args=(--seed "$2")
for b in cordon cordon-world cordon-coordinator cordon-agent; do
  [ -x "$bin/$b" ] || { echo "error: $bin/$b is missing: cargo build --release --workspace" >&2; exit 2; }
done

# Everyone reads the very same resolved scenario; the world writes its own copy into
# the run directory.
resolved=$(mktemp --suffix=.toml)
layout=$("$bin/cordon" check "$scenario" "${seed_args[@]}" --json --resolved "$resolved")
field() { sed -n "s/.*\"$1\":\([0-9]*\).*/\1/p" <<<"$layout"; }
dir=${CORDON_OUT:-$(sed -n 's/.*"run_dir":"\([^"]*\)".*/\1/p' <<<"$layout")}
n_ugv=$(field ugv_count)
n_uav=$(field uav_count)
run_id="launch-$$"
common=(--run-id "$run_id" --scenario "$resolved" --strategy "${CORDON_STRATEGY:-futex}")
force=()
[ "${CORDON_FORCE:-0}" = 1 ] && force=(--force)

pids=()
cleanup() {
  # End whatever is still running by pid (never by name).
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -f "$resolved"
}
trap cleanup EXIT INT TERM

"$bin/cordon-world" "${common[@]}" --out "$dir" "${force[@]}" &
world=$!
pids+=("$world")
common+=(--world-pid "$world")
"$bin/cordon-coordinator" "${common[@]}" &
pids+=("$!")
declare -A remote=()
n_remote=0
if [ -n "${CORDON_LISTEN:-}" ]; then
  [ -n "${CORDON_REMOTE:-}" ] || { echo "error: CORDON_LISTEN needs CORDON_REMOTE (the other host's agents)" >&2; exit 2; }
  while read -r kind id; do
    remote["$kind $id"]=1
    n_remote=$((n_remote + 1))
  done < <(expand "$CORDON_REMOTE")
  "$bin/cordon-gateway" home "${common[@]}" --listen "$CORDON_LISTEN" --remote "$CORDON_REMOTE" &
  pids+=("$!")
fi
for ((i = 0; i < n_ugv; i++)); do
  [ -n "${remote["ugv $i"]:-}" ] || { "$bin/cordon-agent" "${common[@]}" --kind ugv --id "$i" & pids+=("$!"); }
done
for ((i = 0; i < n_uav; i++)); do
  [ -n "${remote["uav $i"]:-}" ] || { "$bin/cordon-agent" "${common[@]}" --kind uav --id "$i" & pids+=("$!"); }
done

status=0
wait "$world" || status=$?
# The others leave on the world's stop frame; wait for them.
for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
pids=()
if [ "$status" -eq 0 ]; then
  echo "launch.sh: $((2 + n_ugv + n_uav - n_remote + (n_remote > 0))) processes done; wrote $dir"
fi
exit "$status"
