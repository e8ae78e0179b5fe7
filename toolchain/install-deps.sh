#!/usr/bin/env bash
# Installs the Debian packages the build needs, and only those that are missing.
# Idempotent and quiet when everything is present. As root it runs apt-get itself;
# otherwise it prints the exact command to run and exits non-zero.
set -euo pipefail

# --hil: this, then what the vcan HIL VM needs (qemu on the host; Debian's kernel, iproute2 and
# can-utils downloaded and unpacked into build/hil, never installed): toolchain/hil/install-hil-deps.sh.
if [ "${1:-}" = --hil ]; then
  "$0"
  exec "$(dirname "$0")/hil/install-hil-deps.sh"
fi

# One package per line: what it gives us.
packages=(
  build-essential   # g++ 12, make
  cmake             # >= 3.25 (bookworm ships 3.25.1)
  ninja-build       # faster incremental builds than make on two cores
  libeigen3-dev     # dense linear algebra (GP reference, VAE)
  libnlopt-cxx-dev  # bounded optimisation (MLE fits, reference maximiser)
  catch2            # Catch2 v2 test framework
  libpng-dev        # PNG output of figures and camera frames
  clang             # libFuzzer (tests/fuzz/run_fuzz.sh): clang 14
  libclang-rt-dev   # libFuzzer's and the sanitizers' runtimes (only recommended by clang)
  g++-aarch64-linux-gnu  # the ECU's cross compiler (tests/cross: the NEON kernels)
  qemu-user         # runs the aarch64 tests on this x86-64 host
  python3           # the CLI tests read JSON with it; the report scripts assemble tables
  python3-canmatrix # tests/bus: an outside decoder of our DBC
  python3-can       # tests/bus: reads candump logs
  clang-format      # the style check (toolchain/check-style.sh, CTest label style)
  clang-tidy        # toolchain/check-style.sh --tidy (not in make test: ~10 s a file)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

[ ${#missing[@]} -eq 0 ] && exit 0

cmd="apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages: ${missing[*]}" >&2
  echo "install-deps: run as root:  apt-get update && $cmd" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# Refresh the package lists only when they are absent or older than a day.
if [ -z "$(find /var/lib/apt/lists -maxdepth 1 -name '*Packages*' -mtime -1 2>/dev/null | head -n 1)" ]; then
  apt-get update -qq
fi
$cmd -qq >/dev/null
