#!/usr/bin/env bash
# Runs a command inside a qemu VM (TCG) that boots Debian's kernel with its CAN modules, so our
# binaries meet a real vcan0 (this host's kernel has no CAN). The initramfs is cached in
# build/hil/images, keyed by the sha256 of this script and of every file that goes into it.
#
# Protocol (for scripts):
#   stdout       the guest's serial console (CR stripped), also saved as OUT_DIR/console.log;
#                the guest prints "ERM-HIL-START uptime=S" before the command and
#                "ERM-HIL-STATUS N" after it;
#   stderr       progress lines "hil: ...";
#   OUT_DIR      guest.log (the command's stdout+stderr) and whatever it wrote to $ERM_OUT;
#   exit status  the guest command's; 124 on timeout; 125 when the guest reported no status
#                (setup failed, kernel panic) or /erm/out did not come back whole.
set -euo pipefail
shopt -s nullglob

usage() {
  cat <<'EOF'
usage: toolchain/hil/vm.sh --bin BIN_DIR --out OUT_DIR [--timeout SECONDS] -- GUEST_COMMAND...
  Boots a VM with vcan0 up and runs GUEST_COMMAND there (busybox sh userland: no bash, no
  python) in /erm/repo (sim/scenarios, runtime/models, runtime/codec/erm.dbc,
  runtime/ecu/erm-ecu.conf, tests/hil, toolchain/hil/smoke_guest.sh), with BIN_DIR's
  executables in /erm/bin and ERM_VCAN_IFACE=vcan0 ERM_BIN=/erm/bin ERM_OUT=/erm/out.
  /erm/out comes back into OUT_DIR, with guest.log and console.log. Default timeout: 900 s.
  Exit status: the guest command's; 124 timeout; 125 no status reported or output lost.
  e.g. toolchain/hil/vm.sh --bin build/release/bin --out /tmp/hil-smoke -- toolchain/hil/smoke_guest.sh
EOF
}

bin="" out="" timeout_s=900
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --help|-h) usage; exit 0 ;;
    --) shift; break ;;
    *) usage >&2; exit 2 ;;
  esac
done
if [ -z "$bin" ] || [ -z "$out" ] || [ $# -eq 0 ] || [ ! -d "$bin" ]; then usage >&2; exit 2; fi

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
hil="$repo/build/hil"
root="$hil/root"  # the unpacked kernel, iproute2 and can-utils (fetch-guest.sh)
die() { echo "hil: $*" >&2; exit 125; }

"$repo/toolchain/install-deps.sh" hil  # quiet when all is there; one line naming what failed
vmlinuz=$(find "$root/boot" -name 'vmlinuz-*' | sort -V | tail -n 1)
kver=${vmlinuz##*/vmlinuz-}
moddir="$root/lib/modules/$kver"

mkdir -p "$out" "$hil/images"
out=$(cd "$out" && pwd)
run=$(mktemp -d "$hil/run.XXXXXX")
# Ending qemu too: timeout(1) runs it in a process group of its own.
trap 'kill "$(cat "$run/timeout.pid" 2>/dev/null)" 2>/dev/null || true; rm -rf "$run"' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
t0=$(date +%s.%N)

# ---- what goes into the initramfs: src[i] lands at dst[i] ----
src=() dst=()
put() { src+=("$1"); dst+=("$2"); }

# BIN_DIR may be rebuilt under us: copy, compare, and copy again when it moved.
copy_bins() {
  rm -rf "$run/bin" && mkdir "$run/bin"
  local f
  for f in "$bin"/*; do
    [ -f "$f" ] && [ -x "$f" ] || continue
    cp "$f" "$run/bin/" && cmp -s "$f" "$run/bin/${f##*/}" || return 1
  done
}
for try in 1 2 3 4 5; do
  copy_bins 2>/dev/null && break
  [ "$try" -lt 5 ] || die "$bin keeps changing; cannot copy it"
  echo "hil: $bin changed while copying; again in 5 s" >&2
  sleep 5
done
tools=("$root/bin/ip" "$root"/usr/bin/{candump,cansend,cangen,canplayer})
for f in "$run"/bin/*; do put "$f" "/erm/bin/${f##*/}"; done
put "$root/bin/ip" /sbin/ip  # iproute2's: busybox's ip has no vcan type
for f in "${tools[@]:1}"; do put "$f" "/usr/bin/${f##*/}"; done
put /bin/busybox /bin/busybox
put "$here/init.sh" /init

# Shared libraries, at the paths the host's ldd resolves (guest and host are the same Debian).
libs=(/lib64/ld-linux-x86-64.so.2)
for f in "$run"/bin/* "${tools[@]}"; do
  ldd_out=$(ldd "$f" 2>/dev/null) || continue  # static binaries and scripts need none
  if grep -q "not found" <<<"$ldd_out"; then die "$f needs libraries this host lacks: $(grep 'not found' <<<"$ldd_out")"; fi
  libs+=($(awk '$2 == "=>" && $3 ~ /^\// {print $3}' <<<"$ldd_out"))
done
for l in $(printf '%s\n' "${libs[@]}" | sort -u); do put "$l" "$l"; done

# Kernel modules, dependencies first (modules.dep); /init insmods them in /erm/modules' order.
declare -A seen=()
add_module() {  # add_module PATH (relative to moddir, as modules.dep names it)
  [ -z "${seen[$1]:-}" ] || return 0
  seen[$1]=1
  local dep name
  for dep in $(sed -n "s|^$1: *||p" "$moddir/modules.dep"); do add_module "$dep"; done
  name=${1##*/}; name=${name%%.ko*}
  put "$moddir/$1" "/lib/modules/$name.ko"  # decompressed when laid in: busybox insmod wants .ko
  echo "$name" >>"$run/modules"
}
for m in can can-raw can-dev vcan; do
  path=$(grep -oE "^[^:]*/$m\.ko(\.xz|\.zst)?:" "$moddir/modules.dep" | tr -d ':') || die "no module $m in $kver"
  add_module "$path"
done
put "$run/modules" /erm/modules

# The repo's data, at the same relative paths.
while IFS= read -r f; do put "$repo/$f" "/erm/repo/$f"; done < <(cd "$repo" && find sim/scenarios \
  runtime/models runtime/codec/erm.dbc runtime/ecu/erm-ecu.conf tests/hil toolchain/hil/smoke_guest.sh -type f | LC_ALL=C sort)

key=$({ sha256sum <"$here/vm.sh"
  paste -d' ' <(printf '%s\n' "${dst[@]}") <(stat -L -c %a "${src[@]}") <(sha256sum "${src[@]}" | cut -d' ' -f1)
} | sha256sum | cut -c1-16)
image="$hil/images/$key.cpio.gz"

# ---- build it when missing (one builder at a time: old images get pruned) ----
exec 9>"$hil/.lock"
flock 9
cached=yes
if [ ! -s "$image" ]; then
  cached=no
  stage="$run/stage"
  mkdir -p "$stage"/{bin,sbin,usr/bin,usr/sbin,proc,sys,dev,tmp}
  mknod "$stage/dev/console" c 5 1  # the kernel opens it for /init before devtmpfs is mounted
  ln -s busybox "$stage/bin/sh"     # /init's interpreter; /init makes the other applet links
  for i in "${!src[@]}"; do
    d="$stage${dst[$i]}"
    mkdir -p "${d%/*}"
    case "${src[$i]}" in
      *.ko.xz) xz -dc "${src[$i]}" >"$d" ;;
      *.ko.zst) zstd -dcq "${src[$i]}" >"$d" ;;
      *) cp -L "${src[$i]}" "$d" ;;
    esac
  done
  chmod 755 "$stage/init"
  (cd "$stage" && find . -mindepth 1 -print0 | LC_ALL=C sort -z | cpio --null -o -H newc -R 0:0 --quiet) \
    | gzip -1 >"$image.tmp"
  mv "$image.tmp" "$image"
  ls -t "$hil"/images/*.cpio.gz | tail -n +4 | xargs -r rm -f  # keep the 3 newest
  rm -rf "$stage"
fi
# The command rides in a second, tiny cpio appended to the cached one (Linux unpacks both), as a
# script of one exec line, each argument single-quoted: spaces and quotes survive.
mkdir -p "$run/cmd/erm"
{ echo '#!/bin/sh'; printf 'exec'; for a in "$@"; do printf " '%s'" "${a//\'/\'\\\'\'}"; done; echo; } \
  >"$run/cmd/erm/guest_command"
chmod +x "$run/cmd/erm/guest_command"
(cd "$run/cmd" && find erm | cpio -o -H newc -R 0:0 --quiet | gzip) | cat "$image" - >"$run/initrd"
flock -u 9
awk -v c="$cached" -v k="$key" -v t="$(date +%s.%N)" -v t0="$t0" \
  'BEGIN { printf "hil: building initramfs (cached: %s) %s in %.1f s\n", c, k, t - t0 }' >&2

# ---- boot ----
# -display none, not -nographic: that also makes SeaBIOS draw on the serial console.
echo "hil: booting $kver (timeout $timeout_s s)" >&2
start=$(date +%s)
# In the background, so that a signal to this script gets to its trap (and ends qemu) at once.
{
  timeout -k 5 "$timeout_s" qemu-system-x86_64 -machine accel=tcg -cpu max -m 1024 -smp 2 -display none \
    -nodefaults -no-reboot -kernel "$vmlinuz" -initrd "$run/initrd" \
    -append "console=ttyS0 quiet loglevel=0 panic=-1" \
    -serial stdio -serial "file:$run/data" </dev/null &
  echo $! >"$run/timeout.pid"
  rc=0 && wait $! || rc=$?
  echo "$rc" 2>/dev/null >"$run/qemu.status" || true  # (gone when the trap ran first)
} | sed -u 's/\r$//' | tee "$out/console.log" &
wait $! || true
qemu_status=$(cat "$run/qemu.status")
took=$(($(date +%s) - start))
if [ "$qemu_status" -eq 124 ] || [ "$qemu_status" -eq 137 ]; then
  echo "hil: timeout after $took s (console: $out/console.log)" >&2
  exit 124
fi

tr -d '\r' <"$run/data" >"$run/data.txt"  # the guest's tty sends CR LF
status=$(sed -n 's/^ERM-HIL-STATUS \([0-9][0-9]*\)$/\1/p' "$run/data.txt")
[ -n "$status" ] || die "guest reported no status in $took s (qemu exit $qemu_status; console: $out/console.log)"
sed -n '/^ERM-OUT-BEGIN$/,/^ERM-OUT-END$/{/^ERM-OUT-/!p}' "$run/data.txt" | base64 -d | tar -xzf - -C "$out" \
  || die "guest's /erm/out came back damaged"
boot=$(sed -n 's/.*ERM-HIL-START uptime=//p' "$out/console.log")
echo "hil: guest exited $status in $took s (guest command started at uptime ${boot:-?} s)" >&2
exit "$status"
