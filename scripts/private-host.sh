#!/usr/bin/env bash
# scripts/private-host.sh N [--give NAME=DIR]... [--share NAME=DIR]... -- COMMAND [ARGS...]
#
# Runs COMMAND as "host N" on this machine: in its own mount namespace (`unshare --mount`,
# root) with a private tmpfs on /dev/shm and on /tmp, so that no shared-memory or
# temporary file of one host can be seen by another. The host sees none of this host's
# /tmp (where a checkout may be); what it needs of this host's files is given explicitly:
# each --give NAME=DIR is bind-mounted read-only at /tmp/.given/NAME (write the paths in
# COMMAND and ARGS that way, e.g. /tmp/.given/bin/cordon), each --share NAME=DIR the same
# but writable (a directory both hosts write into). COMMAND runs in /tmp.
#
# Exit code: that of COMMAND (2: the host could not be made). At the end the host says on
# stderr what COMMAND left in its /dev/shm and /tmp (`host N: nothing left` when no file
# is left; empty directories such as iceoryx2's root, and what was given, do not count).
set -euo pipefail
usage="usage: scripts/private-host.sh N [--give NAME=DIR]... [--share NAME=DIR]... -- COMMAND [ARGS...]"
host=${1:?$usage}
shift
names=()
dirs=()
modes=()
while [ $# -ge 1 ] && [ "$1" != "--" ]; do
  case $1 in
    --give | --share)
      given=${2:?$usage}
      name=${given%%=*}
      dir=${given#*=}
      case $name in '' | *[!A-Za-z0-9_-]* | "$given") echo "error: $1 $given: NAME=DIR, NAME of [A-Za-z0-9_-]" >&2; exit 2 ;; esac
      [ -d "$dir" ] || { echo "error: $1 $given: $dir is not a directory" >&2; exit 2; }
      names+=("$name")
      dirs+=("$(cd "$dir" && pwd)")
      if [ "$1" = --give ]; then modes+=(ro); else modes+=(rw); fi
      shift 2
      ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
done
[ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }
shift
command -v unshare >/dev/null || { echo "error: unshare (util-linux) is needed" >&2; exit 2; }
[ "$(id -u)" = 0 ] || { echo "error: host $host: unshare --mount needs root" >&2; exit 2; }

# the host's /tmp is put together on an empty directory of this host, then moved onto
# /tmp (inside the namespace only; this host keeps an empty directory, removed at the end)
pairs=()
for i in "${!names[@]}"; do pairs+=("${names[$i]}" "${dirs[$i]}" "${modes[$i]}"); done
stage=$(mktemp -d)
trap 'rmdir "$stage" 2>/dev/null || true' EXIT
rc=0
unshare --mount --propagation private -- bash -c '
  set -u
  host=$1 stage=$2 n=$3
  shift 3
  mount -t tmpfs -o mode=1777 tmpfs /dev/shm && mount -t tmpfs -o mode=1777 tmpfs "$stage" || exit 2
  mkdir -p "$stage/.given" || exit 2
  for _ in $(seq 1 "$n"); do
    name=$1 dir=$2 mode=$3
    shift 3
    mkdir "$stage/.given/$name" && mount --bind "$dir" "$stage/.given/$name" &&
      mount -o "remount,bind,$mode" "$stage/.given/$name" || { echo "host $host: cannot give it $dir" >&2; exit 2; }
  done
  mount --move "$stage" /tmp || exit 2
  cd /tmp || exit 2
  "$@"
  rc=$?
  left=$(find /dev/shm /tmp -mindepth 1 -path /tmp/.given -prune -o ! -type d -print)
  if [ -n "$left" ]; then echo "host $host: left behind: $left" >&2; else echo "host $host: nothing left" >&2; fi
  exit $rc' private-host "$host" "$stage" "${#names[@]}" "${pairs[@]}" "$@" || rc=$?
exit "$rc"
