#!/usr/bin/env bash
# The arm64 libraries the aarch64 build links beyond the C and C++ runtimes (which Debian's
# g++-aarch64-linux-gnu brings in /usr/aarch64-linux-gnu): libpng, zlib and NLopt for the
# host tools and tests built alongside the firmware, Eigen and Catch2's headers. Their arm64
# .debs are downloaded with a private apt state (build/aarch64-root/apt: its own package lists,
# an empty dpkg status) and unpacked into build/aarch64-root: the host's dpkg never learns of
# arm64, so nothing of the host (its libc above all) is upgraded or replaced.
# The firmware itself (erm-ecu) links none of them: it is linked statically against the cross
# runtimes. Idempotent: quiet when the root is complete.
# usage: install-sysroot.sh [ROOT]   (default: <repo>/build/aarch64-root)
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
root=${1:-$repo/build/aarch64-root}
setup_name=install-sysroot
source "$repo/toolchain/setup/lib.sh"
packages=(libpng-dev libpng16-16 zlib1g-dev zlib1g libnlopt-dev libnlopt0 libnlopt-cxx-dev libnlopt-cxx0
  libeigen3-dev catch2)

stamp="$root/.complete.$(echo "${packages[*]}" | cksum | cut -d' ' -f1)"
[ -e "$stamp" ] && exit 0

apt_state="$root/apt"
mkdir -p "$apt_state/lists/partial" "$apt_state/cache/archives/partial" "$root/debs"
touch "$apt_state/status"
apt_options=(-o APT::Architecture=arm64 -o APT::Architectures::=arm64
  -o Dir::State="$apt_state" -o Dir::State::Lists="$apt_state/lists" -o Dir::State::status="$apt_state/status"
  -o Dir::Cache="$apt_state/cache" -o APT::Sandbox::User=root)

echo "install-sysroot: fetching the arm64 packages into $root" >&2
step "refresh the arm64 package lists" "" apt-get "${apt_options[@]}" update -q
for p in "${packages[@]}"; do
  download_deb "download arm64 $p" "$root/debs" "$p" "${apt_options[@]}"
  step "unpack arm64 $p" "$p" dpkg-deb -x "$deb" "$root"
done
# Absolute links (libz.so -> /lib/aarch64-linux-gnu/...) would point into the host: into the root.
find "$root" -type l -lname '/*' | while read -r link; do
  ln -sfn "$root$(readlink "$link")" "$link"
done
touch "$stamp"
