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
# Security (docs/hosts.md "Security"): CORDON_TLS=1 makes a throwaway CA and a
# certificate for 127.0.0.1 with openssl and runs over tls/127.0.0.1:PORT;
# CORDON_AUTH=1 makes a user dictionary and a password file and authenticates host 2;
# the files are in a fresh directory under target/ (host 2 cannot see host 1's /tmp),
# removed at the end.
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
proto=tcp
listen_sec=()
join_sec=()
secdir=
if [ "${CORDON_TLS:-0}" = 1 ] || [ "${CORDON_AUTH:-0}" = 1 ]; then
  mkdir -p "$here/target"
  secdir=$(mktemp -d "$here/target/two-hosts-sec.XXXXXX")
fi
if [ "${CORDON_TLS:-0}" = 1 ]; then
  command -v openssl >/dev/null || { echo "error: CORDON_TLS=1 needs openssl" >&2; exit 2; }
  # a CA, and a certificate for 127.0.0.1 signed by it (EC P-256, valid 1 day)
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 1 -subj /CN=cordon-test-ca \
    -keyout "$secdir/ca.key" -out "$secdir/ca.pem" 2>/dev/null
  openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -subj /CN=127.0.0.1 \
    -keyout "$secdir/host.key" -out "$secdir/host.csr" 2>/dev/null
  printf 'subjectAltName=IP:127.0.0.1\n' >"$secdir/san.ext"
  openssl x509 -req -in "$secdir/host.csr" -CA "$secdir/ca.pem" -CAkey "$secdir/ca.key" -CAcreateserial -days 1 \
    -extfile "$secdir/san.ext" -out "$secdir/host.pem" 2>/dev/null
  proto=tls
  listen_sec+=(--tls-cert "$secdir/host.pem" --tls-key "$secdir/host.key")
  join_sec+=(--tls-ca "$secdir/ca.pem")
fi
if [ "${CORDON_AUTH:-0}" = 1 ]; then
  pw=$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')
  printf 'host2:%s\n' "$pw" >"$secdir/users.txt"
  printf '%s\n' "$pw" >"$secdir/password.txt"
  chmod 600 "$secdir/users.txt" "$secdir/password.txt"
  listen_sec+=(--auth-file "$secdir/users.txt")
  join_sec+=(--user host2 --password-file "$secdir/password.txt")
fi
ep="$proto/127.0.0.1:$CORDON_PORT"

pids=()
cleanup() {
  # end whatever is still running by pid (never by name)
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  if [ -n "$secdir" ]; then rm -rf "$secdir"; fi
}
trap cleanup EXIT INT TERM

"$bin/cordon" run "$scenario" "${seed_args[@]}" --out "$out" --listen "$ep" --remote "$remote" \
  "${listen_sec[@]}" "$@" &
pids+=($!)
host1=$!

# host 2: private /dev/shm and /tmp, then the join; what is left there is listed
unshare --mount --propagation private -- sh -c '
  mount -t tmpfs -o mode=1777 tmpfs /dev/shm && mount -t tmpfs -o mode=1777 tmpfs /tmp || exit 2
  b=$1 e=$2 r=$3; shift 3
  "$b/cordon" join "$e" --agents "$r" --timeout-s 30 "$@"; rc=$?
  left=$(find /dev/shm /tmp -mindepth 1 ! -type d)
  if [ -n "$left" ]; then echo "host 2: left behind: $left" >&2; else echo "host 2: nothing left" >&2; fi
  exit $rc' host2 "$bin" "$ep" "$remote" "${join_sec[@]}" &
pids+=($!)
host2=$!

rc=0
wait "$host1" || rc=$?
rc2=0
wait "$host2" || rc2=$?
pids=()
[ "$rc2" = 0 ] || echo "two-hosts: host 2 ended with exit code $rc2" >&2
exit "$rc"
