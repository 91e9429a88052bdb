#!/usr/bin/env bash
# scripts/two-hosts.sh SCENARIO OUT_DIR [SEED] [-- RUN_ARGS...]
#
# One run over two "hosts" on this machine that share nothing but a Zenoh TCP session
# on 127.0.0.1 (docs/hosts.md):
#   host 1: `cordon run SCENARIO --out OUT_DIR --listen tcp/127.0.0.1:PORT --remote SET`
#           (world, coordinator, its agents, its gateway);
#   host 2: `cordon join tcp/127.0.0.1:PORT --agents SET` in its own mount namespace
#           (scripts/private-host.sh: `unshare --mount`, root) with private tmpfs on
#           /dev/shm and /tmp: no shared-memory or temporary file of one host can be seen
#           by the other. Of host 1's files it is given only the binaries (and the
#           security files below), bind-mounted read-only into its /tmp.
# SET is $CORDON_REMOTE, by default the upper half of the UGVs and the last UAV (the
# paper: ugv:19..37,uav:2). PORT is $CORDON_PORT (default: a free one).
# More hosts: CORDON_HOSTS=N (default 2) makes hosts 2..N, each in a mount namespace of
# its own, joining through a gateway and port of its own (host 1 gets one --listen /
# --remote pair per joining host); CORDON_REMOTE is then N-1 sets separated by ';', by
# default the upper half of the UGVs cut into N-1 ranges, the last UAV on host N. RUN_ARGS go to
# host 1's `cordon run` (e.g. --set run.max_time=200). Binaries from $CORDON_BIN
# (default: release/ of $CARGO_TARGET_DIR, or target/release beside this script); the
# checkout and the binaries may be anywhere (under /tmp, in a path with spaces).
# Security (docs/hosts.md "Security"): CORDON_TLS=1 makes a throwaway CA and a
# certificate for 127.0.0.1 with openssl and runs over tls/127.0.0.1:PORT;
# CORDON_AUTH=1 makes a user dictionary and a password file and authenticates host 2;
# the files are in a fresh temporary directory (given to host 2 read-only), removed at
# the end.
# Exit code: that of host 1's run. Host 2 says on stderr what it left in its
# /dev/shm and /tmp (`host 2: nothing left` when no file is left; empty directories
# such as iceoryx2's root do not count).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${CORDON_BIN:-${CARGO_TARGET_DIR:-$here/target}/release}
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
hosts=${CORDON_HOSTS:-2}
case $hosts in '' | *[!0-9]*) echo "error: CORDON_HOSTS=$hosts: a number of hosts, 2 or more" >&2; exit 2 ;; esac
[ "$hosts" -ge 2 ] || { echo "error: CORDON_HOSTS=$hosts: 2 or more" >&2; exit 2; }
joiners=$((hosts - 1))
remotes=()
if [ -n "${CORDON_REMOTE:-}" ]; then
  IFS=';' read -r -a remotes <<<"$CORDON_REMOTE"
else
  lo=$((n_ugv / 2))
  span=$((n_ugv - lo))
  [ "$span" -ge "$joiners" ] || { echo "error: $joiners joining hosts but only $span UGVs to give them" >&2; exit 2; }
  for i in $(seq 0 $((joiners - 1))); do
    a=$((lo + i * span / joiners))
    b=$((lo + (i + 1) * span / joiners - 1))
    set_i="ugv:$a..$b"
    [ "$i" = $((joiners - 1)) ] && set_i="$set_i,uav:$((n_uav - 1))"
    remotes+=("$set_i")
  done
fi
[ "${#remotes[@]}" = "$joiners" ] ||
  { echo "error: CORDON_REMOTE has ${#remotes[@]} sets for $joiners joining hosts (';' between them)" >&2; exit 2; }
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
ports=("${CORDON_PORT:-$(free_port)}")
while [ "${#ports[@]}" -lt "$joiners" ]; do
  p=$(free_port)
  case " ${ports[*]} " in *" $p "*) ;; *) ports+=("$p") ;; esac
done
proto=tcp
listen_sec=()
join_sec=()
secdir=
if [ "${CORDON_TLS:-0}" = 1 ] || [ "${CORDON_AUTH:-0}" = 1 ]; then
  secdir=$(mktemp -d)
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
  join_sec+=(--tls-ca /tmp/.given/sec/ca.pem)
fi
if [ "${CORDON_AUTH:-0}" = 1 ]; then
  pw=$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')
  printf 'host2:%s\n' "$pw" >"$secdir/users.txt"
  printf '%s\n' "$pw" >"$secdir/password.txt"
  chmod 600 "$secdir/users.txt" "$secdir/password.txt"
  listen_sec+=(--auth-file "$secdir/users.txt")
  join_sec+=(--user host2 --password-file /tmp/.given/sec/password.txt)
fi
eps=()
listen_args=()
for i in $(seq 0 $((joiners - 1))); do
  eps+=("$proto/127.0.0.1:${ports[$i]}")
  listen_args+=(--listen "${eps[$i]}" --remote "${remotes[$i]}")
done

pids=()
cleanup() {
  # end whatever is still running by pid (never by name)
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  if [ -n "$secdir" ]; then rm -rf "$secdir"; fi
}
trap cleanup EXIT INT TERM

"$bin/cordon" run "$scenario" "${seed_args[@]}" --out "$out" "${listen_args[@]}" "${listen_sec[@]}" "$@" &
pids+=($!)
host1=$!

# hosts 2..N: private /dev/shm and /tmp each, given the binaries (and the security
# files), then the join; what is left there is listed
give=(--give "bin=$bin")
if [ -n "$secdir" ]; then give+=(--give "sec=$secdir"); fi
# the gateways' hop logs (docs/hosts.md "The hop log"): one directory every host writes into
hop_env=()
if [ -n "${CORDON_HOP_LOG:-}" ]; then
  give+=(--share "hops=$CORDON_HOP_LOG")
  hop_env=(CORDON_HOP_LOG=/tmp/.given/hops)
fi
joined=()
for i in $(seq 0 $((joiners - 1))); do
  bash "$here/scripts/private-host.sh" "$((i + 2))" "${give[@]}" -- env "${hop_env[@]}" \
    /tmp/.given/bin/cordon join "${eps[$i]}" --agents "${remotes[$i]}" --timeout-s 30 "${join_sec[@]}" &
  pids+=($!)
  joined+=($!)
done

rc=0
wait "$host1" || rc=$?
for i in "${!joined[@]}"; do
  rci=0
  wait "${joined[$i]}" || rci=$?
  [ "$rci" = 0 ] || echo "two-hosts: host $((i + 2)) ended with exit code $rci" >&2
done
pids=()
exit "$rc"
