#!/usr/bin/env bash
# The one installer: what each purpose needs, and only what is missing. Idempotent and quiet
# when everything is present. As root it runs apt-get itself; otherwise it names the command to
# run as root and exits 1. Every failure is one line naming the step, the package and the
# command (toolchain/setup/lib.sh), never a silent exit.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: toolchain/install-deps.sh [PURPOSE...]      (default: build)
  build    compile the tree and run the demo             (make release, make demo)
  test     what the suites run beyond build: libFuzzer, the sanitizers' runtimes, the bus
           decoders, the style check
  aarch64  the cross compiler and qemu-user, then the private arm64 root
           (toolchain/aarch64/install-sysroot.sh)        (make aarch64, make ecu)
  hil      qemu-system and the initramfs tools, then the guest's kernel, iproute2 and can-utils
           (toolchain/hil/fetch-guest.sh)                (make hil)
  fresh    mmdebstrap, for toolchain/fresh-root.sh       (make fresh, .ci/run)
  all      build test aarch64 hil: everything make test needs
Each purpose's Debian packages are listed, one per line with why, in toolchain/setup/packages/.
EOF
}

here=$(cd "$(dirname "$0")" && pwd)
setup_name=install-deps
source "$here/setup/lib.sh"

purposes=()
for arg in "${@:-build}"; do
  case "$arg" in
    -h | --help) usage; exit 0 ;;
    all) purposes+=(build test aarch64 hil) ;;
    build | test | aarch64 | hil | fresh) purposes+=("$arg") ;;
    *) echo "install-deps: unknown purpose '$arg' (build, test, aarch64, hil, fresh, all)" >&2; exit 2 ;;
  esac
done

for purpose in "${purposes[@]}"; do
  list=$(read_list "$here/setup/packages/$purpose.txt")
  mapfile -t packages <<<"$list"
  install_packages "install $purpose packages" "${packages[@]}"
  case "$purpose" in
    aarch64) "$here/aarch64/install-sysroot.sh" ;;
    hil) "$here/hil/fetch-guest.sh" ;;
  esac
done
