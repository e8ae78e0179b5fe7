#!/usr/bin/env bash
# Installs what the HIL VM harness (toolchain/hil/vm.sh) needs, and only what is missing.
# Idempotent and quiet when everything is present.
#   host packages: qemu, busybox-static, cpio (run on the host);
#   guest packages: Debian's kernel, iproute2, can-utils: only downloaded (build/hil/debs) and
#   unpacked (build/hil/root), never installed: the host's kernel has no CAN, the guest's has.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
hil="$repo/build/hil"

host_packages=(
  qemu-system-x86  # qemu-system-x86_64 (TCG: no KVM here)
  busybox-static   # the guest's userland: one static binary
  cpio             # packs the initramfs
  xz-utils         # the kernel's modules are .ko.xz; busybox insmod wants plain .ko
  gzip             # compresses the initramfs
  kmod             # depmod, when the kernel package ships no modules.dep
)

refresh_lists() {  # only when the package lists are absent or older than a day
  if [ -z "$(find /var/lib/apt/lists -maxdepth 1 -name '*Packages*' -mtime -1 2>/dev/null | head -n 1)" ]; then
    apt-get update -qq
  fi
}

installed=" $(dpkg-query -W -f='${db:Status-Abbrev}${Package} ' "${host_packages[@]}" 2>/dev/null | tr -s ' ') "
missing=()
for p in "${host_packages[@]}"; do
  [[ "$installed" == *" ii $p "* ]] || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-hil-deps: missing packages: ${missing[*]}; run as root" >&2
    exit 1
  fi
  echo "install-hil-deps: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  refresh_lists
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Guest packages: fetched once; the kept .debs pin the guest (rm -rf build/hil to move on).
mkdir -p "$hil/debs" "$hil/root"
fetch() {  # fetch PACKAGE: its .deb into build/hil/debs unless one is there, unpacked into root
  local deb
  deb=$(find "$hil/debs" -maxdepth 1 -name "${1}_*.deb" | head -n 1)
  if [ -z "$deb" ]; then
    echo "install-hil-deps: downloading $1" >&2
    refresh_lists
    # As root, apt's sandbox user cannot write here: download as root, without its warning.
    (cd "$hil/debs" && apt-get download -qq -o APT::Sandbox::User=root "$1" >/dev/null)
    deb=$(find "$hil/debs" -maxdepth 1 -name "${1}_*.deb" | head -n 1)
    [ -n "$deb" ] || { echo "install-hil-deps: apt-get download $1 gave no .deb" >&2; exit 1; }
  fi
  local stamp="$hil/root/.unpacked.$(basename "$deb")"
  if [ ! -e "$stamp" ]; then
    dpkg-deb -x "$deb" "$hil/root"
    touch "$stamp"
    unpacked=yes
  fi
}
unpacked=no

# The kernel: the package that Debian's linux-image-amd64 points at now, or the one kept before.
kernel_pkg=$(find "$hil/debs" -maxdepth 1 -name 'linux-image-6.1*-amd64_*.deb' -printf '%f\n' | sed 's/_.*//' | head -n 1)
if [ -z "$kernel_pkg" ]; then
  refresh_lists
  kernel_pkg=$(apt-cache depends linux-image-amd64 | sed -n 's/^ *Depends: \(linux-image-6\.1[^ ]*-amd64\)$/\1/p' | head -n 1)
  [ -n "$kernel_pkg" ] || { echo "install-hil-deps: no linux-image-6.1*-amd64 behind linux-image-amd64" >&2; exit 1; }
fi
for p in "$kernel_pkg" iproute2 can-utils; do fetch "$p"; done

# The kernel package leaves modules.dep to its postinst (depmod): make it in the private root.
kver=${kernel_pkg#linux-image-}
if [ ! -s "$hil/root/lib/modules/$kver/modules.dep" ]; then
  depmod -b "$hil/root" "$kver"
fi

# The guest runs ip and can-utils with the host's shared libraries (the same Debian release):
# they must all resolve here (vm.sh checks again each time).
[ "$unpacked" = yes ] || exit 0
for b in "$hil/root/bin/ip" "$hil/root/usr/bin/candump" "$hil/root/usr/bin/cansend"; do
  if ldd "$b" | grep -q "not found"; then
    echo "install-hil-deps: $b needs libraries this host lacks:" >&2
    ldd "$b" | grep "not found" >&2
    exit 1
  fi
done
