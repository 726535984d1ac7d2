#!/usr/bin/env bash
# A developer's check of the README's two commands on a fresh machine: makes
# a minimal Debian 12 root with debootstrap (--variant=minbase, plus git to
# clone with), clones this checkout's HEAD into it, and runs scripts/run.sh,
# then scripts/test.sh there under chroot, printing each command's exit
# status and time. The root gets this machine's apt sources, so it installs
# from the same archive. Needs root; not part of the test command.
#   scripts/fresh_check.sh [--keep] [--dir DIR] [--only run|test]
#     --keep      leave the root in place (it is removed by default)
#     --dir DIR   where to make it (default: a new folder under /var/tmp)
#     --only X    run only one of the two commands (test.sh installs and builds on its own)
# Each command's whole output goes to DIR/logs/<command>.log; the last lines
# of a failing one are printed.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
keep=0
dir=""
only=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --keep) keep=1 ;;
    --dir) dir=${2:?fresh_check.sh: --dir needs a folder}; shift ;;
    --only)
      only=${2:-}
      [[ "$only" == run || "$only" == test ]] || { echo "fresh_check.sh: --only takes run or test" >&2; exit 2; }
      shift ;;
    *) echo "fresh_check.sh: unknown option '$1' (allowed: --keep, --dir DIR, --only run|test)" >&2; exit 2 ;;
  esac
  shift
done
if [[ $(id -u) -ne 0 ]]; then
  echo "fresh_check.sh: debootstrap, mount and chroot need root (run it with sudo)" >&2
  exit 2
fi
if ! command -v debootstrap >/dev/null; then
  echo "fresh_check.sh: installing debootstrap"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap >/dev/null
fi

# The archive this machine installs from: the first Debian URI of its sources.
mirror=$(sed -n 's/^URIs:[[:space:]]*\([^[:space:]]*\).*/\1/p' /etc/apt/sources.list.d/*.sources 2>/dev/null |
  grep -v security | head -n 1 || true)
if [[ -z "$mirror" ]]; then
  mirror=$(sed -n 's/^deb[[:space:]]\+\(\[[^]]*\][[:space:]]\+\)\?\([^[:space:]]*\)[[:space:]]\+bookworm[[:space:]].*/\2/p' \
    /etc/apt/sources.list 2>/dev/null | head -n 1 || true)
fi
mirror=${mirror:-http://deb.debian.org/debian}

if [[ -z "$dir" ]]; then
  dir=$(mktemp -d /var/tmp/asmc-fresh.XXXXXX)
elif [[ -e "$dir" && -n "$(ls -A "$dir" 2>/dev/null)" ]]; then
  echo "fresh_check.sh: --dir $dir is not empty (give a new or empty folder)" >&2
  exit 2
fi
mkdir -p "$dir/logs"
root="$dir/root"

unmount_all() {  # every mount under the root, deepest first
  local m
  if [[ -d "$root" ]]; then
    while read -r m; do
      umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || true
    done < <(awk -v r="$(realpath "$root")" '$2 == r || index($2, r "/") == 1 { print $2 }' /proc/mounts | sort -r)
  fi
}
cleanup() {
  unmount_all
  if [[ $keep -eq 0 ]]; then
    # Only once nothing is mounted below it: rm must never reach the host's /dev or /proc.
    if ! awk -v r="$(realpath "$dir")" 'index($2, r "/") == 1 { found = 1 } END { exit !found }' /proc/mounts; then
      rm -rf "$dir"
    else
      echo "fresh_check.sh: $dir still has mounts; left in place" >&2
    fi
  else
    echo "fresh_check.sh: the root is kept at $root (logs in $dir/logs)"
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

t0=$SECONDS
echo "fresh_check: debootstrap --variant=minbase bookworm from $mirror into $root"
if ! debootstrap --variant=minbase --include=git,ca-certificates bookworm "$root" "$mirror" \
  >"$dir/logs/debootstrap.log" 2>&1; then
  tail -n 20 "$dir/logs/debootstrap.log" >&2
  echo "fresh_check.sh: debootstrap failed (log above)" >&2
  exit 1
fi
# This machine's sources (suites, security, snapshot pins) and name server.
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list; do
  [[ -f "$f" ]] && cp "$f" "$root$f"
done
cp /etc/resolv.conf "$root/etc/resolv.conf"
commit=$(git -C "$src" rev-parse --short HEAD)
git clone -q --no-hardlinks "$src" "$root/root/asmc"
if [[ -n "$(git -C "$src" status --porcelain --untracked-files=no)" ]]; then
  echo "fresh_check: note: the checkout has uncommitted changes; the root gets the commit $commit only"
fi
echo "fresh_check: root ready in $((SECONDS - t0)) s, asmc at $commit"

mount -t proc proc "$root/proc"
mount -t sysfs sysfs "$root/sys"
mount --bind /dev "$root/dev"
mount --bind /dev/pts "$root/dev/pts"
mount -t tmpfs -o mode=1777 tmpfs "$root/dev/shm"  # Open MPI's shared memory

status=0
run_in_root() {  # run_in_root NAME: runs scripts/NAME.sh in the root's clone, timed
  local name=$1 start=$SECONDS rc=0
  chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    /bin/bash -c "cd /root/asmc && scripts/$name.sh" >"$dir/logs/$name.log" 2>&1 || rc=$?
  local took=$((SECONDS - start))
  if [[ $rc -ne 0 ]]; then
    tail -n 40 "$dir/logs/$name.log"
    status=1
  fi
  printf 'fresh_check: scripts/%s.sh exited %d after %d s (%dm%02ds)\n' "$name" "$rc" "$took" $((took / 60)) $((took % 60))
  return 0
}
[[ "$only" == test ]] || run_in_root run
[[ "$only" == run ]] || run_in_root test
grep -h '^test.sh:\|^main job finished' "$dir/logs/"*.log 2>/dev/null | sed 's/^/fresh_check:   /' || true
exit $status
