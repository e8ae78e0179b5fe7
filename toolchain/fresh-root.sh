#!/usr/bin/env bash
# Runs a command in a fresh clone of this repository inside a fresh Debian 12 root: what a new
# user's machine has (essential packages, apt, git, make), so a missing install step fails here
# however much this host already has. CI runs the README's two commands so (.ci/run).
set -euo pipefail

usage() {
  cat <<'EOF'
usage: toolchain/fresh-root.sh [--keep] [--] COMMAND
  Clones this repository's HEAD into a fresh Debian 12 root and runs COMMAND (one shell
  command line, e.g. 'make demo && make test') there as root, in /work/erm, with a clean
  environment. Uncommitted changes are not in the clone: commit them to test them.
  The root: mmdebstrap --variant=apt --include=ca-certificates,git,make bookworm, with this
  host's apt sources and Acquire options (how this machine reaches Debian's registry). Its
  tarball is cached in $ERM_FRESH_CACHE (default /var/cache/erm/fresh-root), one per day it was
  built, rebuilt when older than 7 days; unpacked under $ERM_FRESH_DIR (default /var/tmp).
  Mounted in it: /proc, /sys (read-only), /dev (bound), a private tmpfs on /dev/shm. On every
  exit path the processes left in the root are killed, everything is unmounted, and the root is
  removed (kept with --keep, or when a mount cannot be undone: it then says so).
  Needs root and mmdebstrap (toolchain/install-deps.sh fresh).
  Exit status: COMMAND's; 1 when the root could not be made.
EOF
}

keep=no
while [ $# -gt 0 ]; do
  case "$1" in
    --keep) keep=yes; shift ;;
    -h | --help) usage; exit 0 ;;
    --) shift; break ;;
    -*) echo "fresh-root: unknown option $1 (--help)" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { usage >&2; exit 2; }
command_line="$*"

repo=$(cd "$(dirname "$0")/.." && pwd)
cache=${ERM_FRESH_CACHE:-/var/cache/erm/fresh-root}
say() { echo "fresh-root: $*" >&2; }
die() { say "$*"; exit 1; }
[ "$(id -u)" -eq 0 ] || die "needs root (mmdebstrap, mount, chroot)"
command -v mmdebstrap >/dev/null || die "mmdebstrap not found; run toolchain/install-deps.sh fresh"
[ -z "$(git -C "$repo" status --porcelain --untracked-files=no)" ] ||
  say "the working tree has uncommitted changes; the root gets HEAD $(git -C "$repo" rev-parse --short HEAD)"

# ---- the tarball: cached per day, keyed by what goes into it ----
sources=() aptopts=()
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
  [ -s "$f" ] && sources+=("$f")
done
for f in /etc/apt/apt.conf.d/*; do
  grep -qs '^ *Acquire::' "$f" && aptopts+=(--aptopt="$f")
done
mm_args=(--variant=apt --format=tar --include=ca-certificates,git,make "${aptopts[@]}" bookworm)
key=$(cat <(printf '%s\n' "${mm_args[@]}") "${sources[@]}" "${aptopts[@]#--aptopt=}" | sha256sum | cut -c1-12)
mkdir -p "$cache"
exec 8>"$cache/.lock"
flock 8
tarball=$(find "$cache" -maxdepth 1 -name "bookworm-$key-*.tar" -mtime -7 | sort | tail -n 1)
if [ -z "$tarball" ]; then
  tarball="$cache/bookworm-$key-$(date -u +%Y%m%d).tar"
  say "building the root ($tarball; about a minute)"
  mmdebstrap --quiet "${mm_args[@]}" "$tarball.partial" "${sources[@]}" ||
    die "step 'build the root' failed: \`mmdebstrap ${mm_args[*]} $tarball.partial ${sources[*]}\`"
  mv "$tarball.partial" "$tarball"
  find "$cache" -maxdepth 1 -name 'bookworm-*.tar' ! -path "$tarball" -delete
fi
flock -u 8

# ---- unpack, mount; undo all of it on every exit path ----
root=$(mktemp -d "${ERM_FRESH_DIR:-/var/tmp}/erm-fresh.XXXXXX")
mounts=()
mounted_under_root() { awk -v r="$root/" 'index($5, r) == 1 { print $5 }' /proc/self/mountinfo; }
kill_root_processes() {
  local pid i
  for i in $(seq 50); do
    local left=0
    for pid in /proc/[0-9]*; do
      [ "$(readlink "$pid/root" 2>/dev/null)" = "$root" ] || continue
      kill -KILL "${pid#/proc/}" 2>/dev/null || true
      left=1
    done
    [ "$left" = 1 ] || return 0
    sleep 0.2
  done
}
cleanup() {
  set +e
  [ -n "${child:-}" ] && kill -TERM "$child" 2>/dev/null
  kill_root_processes
  local i
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do
    umount "${mounts[$i]}" 2>/dev/null || umount -l "${mounts[$i]}"
  done
  local left
  left=$(mounted_under_root)
  if [ -n "$left" ]; then
    say "still mounted, so the root stays: $left"
  elif [ "$keep" = yes ]; then
    say "kept $root"
  else
    rm -rf --one-file-system "$root"
  fi
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
mount_in() {  # mount_in TARGET MOUNT_ARGS...: mount under the root, remembered for cleanup
  local target="$root$1"
  shift
  mount "$@" "$target" || die "step 'mount $target' failed: \`mount $* $target\`"
  mounts+=("$target")
}

t0=$(date +%s)
tar -xf "$tarball" -C "$root" || die "step 'unpack the root' failed: \`tar -xf $tarball -C $root\`"
cp -L /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
mount_in /proc -t proc proc
mount_in /sys -t sysfs -o ro sysfs
mount_in /dev --bind /dev
mount_in /dev/shm -t tmpfs -o mode=1777,size=1g tmpfs
git clone -q --no-hardlinks "$repo" "$root/work/erm" || die "step 'clone' failed: \`git clone $repo $root/work/erm\`"
git -C "$root/work/erm" checkout -q --detach "$(git -C "$repo" rev-parse HEAD)"
say "root ready in $(($(date +%s) - t0)) s: $(git -C "$root/work/erm" log -1 --format='%h %s' | cut -c1-72)"

# ---- the command, in the background so that a signal reaches the trap at once ----
say "running: $command_line"
t1=$(date +%s)
chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM="${TERM:-dumb}" \
  PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  /bin/bash -c "cd /work/erm && $command_line" &
child=$!
status=0
wait "$child" || status=$?
child=""
took=$(($(date +%s) - t1))
say "'$command_line' exited $status after $((took / 60)) min $((took % 60)) s"
exit "$status"
