#!/usr/bin/env bash
# scripts/two-hosts.sh SCENARIO OUT_DIR [SEED] [-- RUN_ARGS...]
#
# One run over two "hosts" on this machine that share nothing but a Zenoh TCP session
# on 127.0.0.1 (docs/hosts.md):
#   host 1: `cordon run SCENARIO --out OUT_DIR --listen tcp/127.0.0.1:PORT --remote SET`
#           (world, coordinator, its agents, its gateway);
#   host 2: `cordon join tcp/127.0.0.1:PORT --agents SET` in its own mount namespace
#           (`unshare --mount`, root) with private tmpfs on /dev/shm and /tmp: no
#           shared-memory file of one host can be seen by the other.
# SET is $CORDON_REMOTE, by default the upper half of the UGVs and the last UAV (the
# paper: ugv:19..37,uav:2). PORT is $CORDON_PORT (default: a free one). RUN_ARGS go to
# host 1's `cordon run` (e.g. --set run.max_time=200). Binaries from $CORDON_BIN
# (default target/release beside this script; not under /tmp: host 2 cannot see it).
# Exit code: that of host 1's run. Host 2 says on stderr what it left in its
# /dev/shm and /tmp (`host 2: nothing left` when no file is left; empty directories
# such as iceoryx2's root do not count).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${CORDON_BIN:-$here/target/release}
usage="usage: scripts/two-hosts.sh SCENARIO OUT_DIR [SEED] [-- RUN_ARGS...]"
scenario=${1:?$usage}
out=${2:?$usage}
shift 2
seed_args=()
if [ $# -ge 1 ] && [ "$1" != "--" ]; then seed_args=(--seed "$1"); shift; fi
[ $# -ge 1 ] && [ "$1" = "--" ] && shift
for b in cordon cordon-world cordon-coordinator cordon-agent cordon-gateway; do
  [ -x "$bin/$b" ] || { echo "error: $bin/$b is missing: cargo build --release --workspace" >&2; exit 2; }
done
command -v unshare >/dev/null || { echo "error: unshare (util-linux) is needed" >&2; exit 2; }

layout=$("$bin/cordon" check "$scenario" "${seed_args[@]}" --json)
field() { sed -n "s/.*\"$1\":\([0-9]*\).*/\1/p" <<<"$layout"; }
n_ugv=$(field ugv_count)
n_uav=$(field uav_count)
remote=${CORDON_REMOTE:-ugv:$((n_ugv / 2))..$((n_ugv - 1)),uav:$((n_uav - 1))}
if [ -z "${CORDON_PORT:-}" ]; then
  CORDON_PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
fi
ep="tcp/127.0.0.1:$CORDON_PORT"

pids=()
cleanup() {
  # end whatever is still running by pid (never by name)
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
}
trap cleanup EXIT INT TERM

"$bin/cordon" run "$scenario" "${seed_args[@]}" --out "$out" --listen "$ep" --remote "$remote" "$@" &
pids+=($!)
host1=$!

# host 2: private /dev/shm and /tmp, then the join; what is left there is listed
unshare --mount --propagation private -- sh -c '
  mount -t tmpfs -o mode=1777 tmpfs /dev/shm && mount -t tmpfs -o mode=1777 tmpfs /tmp || exit 2
  "$1/cordon" join "$2" --agents "$3" --timeout-s 30; rc=$?
  left=$(find /dev/shm /tmp -mindepth 1 ! -type d)
  if [ -n "$left" ]; then echo "host 2: left behind: $left" >&2; else echo "host 2: nothing left" >&2; fi
  exit $rc' host2 "$bin" "$ep" "$remote" &
pids+=($!)
host2=$!

rc=0
wait "$host1" || rc=$?
rc2=0
wait "$host2" || rc2=$?
pids=()
[ "$rc2" = 0 ] || echo "two-hosts: host 2 ended with exit code $rc2" >&2
exit "$rc"
