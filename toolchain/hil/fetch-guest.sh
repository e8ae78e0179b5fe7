#!/usr/bin/env bash
# The HIL VM's guest (toolchain/hil/vm.sh): Debian's kernel, iproute2 and can-utils, downloaded
# into build/hil/debs and unpacked into build/hil/root, never installed (this host's kernel has
# no CAN, the guest's has). Idempotent and quiet when complete; the kept .debs pin the guest
# (rm -rf build/hil to move on). The host's packages come first: toolchain/install-deps.sh hil
# runs both. Every failure is one line naming the step, the package and the command.
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
hil="$repo/build/hil"
setup_name=fetch-guest
source "$repo/toolchain/setup/lib.sh"

mkdir -p "$hil/debs" "$hil/root"
unpacked=no
fetch() {  # fetch PACKAGE: its .deb into build/hil/debs unless one is there, unpacked into root
  download_deb "download the guest's $1" "$hil/debs" "$1"
  local stamp="$hil/root/.unpacked.$(basename "$deb")"
  if [ ! -e "$stamp" ]; then
    step "unpack the guest's $1" "$1" dpkg-deb -x "$deb" "$hil/root"
    touch "$stamp"
    unpacked=yes
  fi
}

# The kernel: the package that Debian's linux-image-amd64 points at now, or the one kept before.
kernel_pkg=$(find "$hil/debs" -maxdepth 1 -name 'linux-image-6.1*-amd64_*.deb' -printf '%f\n' | sed 's/_.*//' | head -n 1)
if [ -z "$kernel_pkg" ]; then
  refresh_lists
  step "find the guest's kernel" linux-image-amd64 apt-cache depends linux-image-amd64
  kernel_pkg=$(sed -n 's/^ *Depends: \(linux-image-6\.1[^ ]*-amd64\)$/\1/p' "$setup_log" | head -n 1)
  [ -n "$kernel_pkg" ] || fail "find the guest's kernel" linux-image-amd64 \
    "\`apt-cache depends linux-image-amd64\` names no linux-image-6.1*-amd64"
fi
for p in "$kernel_pkg" iproute2 can-utils; do fetch "$p"; done

# The kernel package leaves modules.dep to its postinst (depmod): make it in the private root.
kver=${kernel_pkg#linux-image-}
if [ ! -s "$hil/root/lib/modules/$kver/modules.dep" ]; then
  step "index the guest's kernel modules" kmod depmod -b "$hil/root" "$kver"
fi

# The guest runs ip and can-utils with the host's shared libraries (the same Debian release):
# they must all resolve here (vm.sh checks again each time).
[ "$unpacked" = yes ] || exit 0
for b in "$hil/root/bin/ip" "$hil/root/usr/bin/candump" "$hil/root/usr/bin/cansend"; do
  if ldd "$b" | grep -q "not found"; then
    fail "check the guest's tools" "" "$b needs libraries this host lacks: $(ldd "$b" | grep 'not found' | tr -s ' \n' ' ')"
  fi
done
