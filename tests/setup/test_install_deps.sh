#!/usr/bin/env bash
# The installer's failure paths (toolchain/install-deps.sh and the steps it runs: setup/lib.sh,
# hil/fetch-guest.sh, aarch64/install-sysroot.sh), driven by stand-ins for apt-get, apt-cache,
# dpkg-query, dpkg-deb, depmod and id on PATH: every failure must be one line naming the step,
# the package and the command, never a silent exit. The scripts run from a copy of toolchain/
# in a scratch tree, so nothing here touches build/ or the host's packages.
# usage: test_install_deps.sh REPO
set -u
repo="$1"
source "$repo/tests/cli/checks.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

tree="$work/tree"
mkdir -p "$tree/toolchain/hil" "$tree/toolchain/aarch64" "$work/stub" "$work/lists"
cp -r "$repo/toolchain/setup" "$tree/toolchain/"
cp "$repo/toolchain/install-deps.sh" "$tree/toolchain/"
cp "$repo/toolchain/hil/fetch-guest.sh" "$tree/toolchain/hil/"
cp "$repo/toolchain/aarch64/install-sysroot.sh" "$tree/toolchain/aarch64/"

# The stand-ins. State: $work/installed (one package a line), $work/calls (every apt-get call);
# STUB_UID, STUB_FAIL (update, install, download:PACKAGE, unpack:PACKAGE), STUB_INSTALL_LIES
# (install succeeds and installs nothing), STUB_NO_KERNEL.
cat >"$work/stub/dpkg-query" <<'STUB'
#!/bin/sh
eval pkg=\${$#}
if grep -qx "$pkg" "$STUB_STATE/installed"; then printf 'install ok installed'; exit 0; fi
echo "dpkg-query: no packages found matching $pkg" >&2
exit 1
STUB
cat >"$work/stub/apt-get" <<'STUB'
#!/bin/sh
echo "apt-get $*" >>"$STUB_STATE/calls"
args=$(for a in "$@"; do case "$a" in -*|*=*|*::*) ;; *) echo "$a" ;; esac; done)
verb=$(echo "$args" | head -n 1)
pkgs=$(echo "$args" | tail -n +2)
case "$verb" in
  update) [ "${STUB_FAIL:-}" = update ] && { echo "E: Failed to fetch http://deb.debian.org/debian/dists/bookworm/InRelease" >&2; exit 100; } ;;
  install)
    [ "${STUB_FAIL:-}" = install ] && { echo "E: Unable to locate package $(echo $pkgs | cut -d' ' -f1)" >&2; exit 100; }
    [ -n "${STUB_INSTALL_LIES:-}" ] || echo "$pkgs" >>"$STUB_STATE/installed" ;;
  download)
    for p in $pkgs; do
      [ "${STUB_FAIL:-}" = "download:$p" ] && { echo "E: Can't find a source to download version of '$p'" >&2; exit 100; }
      : >"${p}_1.0_amd64.deb"
    done ;;
esac
exit 0
STUB
cat >"$work/stub/apt-cache" <<'STUB'
#!/bin/sh
[ -n "${STUB_NO_KERNEL:-}" ] || echo "  Depends: linux-image-6.1.0-99-amd64"
STUB
cat >"$work/stub/dpkg-deb" <<'STUB'
#!/bin/sh
case "$2" in *"${STUB_FAIL#unpack:}"_*) [ "${STUB_FAIL:-}" != "${STUB_FAIL#unpack:}" ] && { echo "dpkg-deb: error: '$2' is not a Debian format archive" >&2; exit 2; } ;; esac
mkdir -p "$3/bin" "$3/usr/bin" && cp /bin/true "$3/bin/ip" && cp /bin/true "$3/usr/bin/candump" && cp /bin/true "$3/usr/bin/cansend"
STUB
printf '#!/bin/sh\nmkdir -p "$2/lib/modules/$3" && echo x >"$2/lib/modules/$3/modules.dep"\n' >"$work/stub/depmod"
printf '#!/bin/sh\n[ "$1" = -u ] && { echo "${STUB_UID:-0}"; exit 0; }\nexec /usr/bin/id "$@"\n' >"$work/stub/id"
chmod +x "$work/stub"/*
all_packages() { cat "$tree"/toolchain/setup/packages/*.txt | sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d'; }

# run ENV... -- SCRIPT ARGS...: one run from a clean state (everything installed but what the
# caller removes with `lacking`); stderr in $err, status in $status.
lacking=""
run() {
  local envs=()
  while [ "$1" != -- ]; do envs+=("$1"); shift; done
  shift
  all_packages | grep -vxF -f <(printf '%s\n' $lacking) >"$work/installed" || true
  : >"$work/calls"
  rm -rf "$tree/build" "$work/aroot"
  err=$(env PATH="$work/stub:$PATH" STUB_STATE="$work" ERM_APT_LISTS="$work/lists" "${envs[@]}" "$@" 2>&1 >/dev/null)
  status=$?
}
first_line() { grep -v ": installing \|^    \|: fetching " <<<"$err" | head -n 1; }
unindented() { grep -vc '^    ' <<<"$err"; }
lists_fresh() { touch "$work/lists/deb.debian.org_dists_bookworm_main_binary-amd64_Packages"; }
lists_stale() { rm -f "$work/lists"/*Packages*; }
lists_fresh

# Nothing missing: quiet, nothing installed.
lacking=""
run -- "$tree/toolchain/install-deps.sh" build
check "all present: exit 0" test "$status" = 0
check "all present: silent" test -z "$err"
check "all present: apt-get not called" test ! -s "$work/calls"

# Not root: the command to run, one line.
lacking="cmake catch2"
run STUB_UID=1000 -- "$tree/toolchain/install-deps.sh" build
check "not root: exit 1" test "$status" = 1
check "not root: one line naming the step, the packages and the command" \
  one_line_naming "$err" "step 'install build packages'" "cmake catch2" "apt-get install -y -q --no-install-recommends cmake catch2"

# A package list that cannot be read.
mv "$tree/toolchain/setup/packages/test.txt" "$work/test.txt"
run -- "$tree/toolchain/install-deps.sh" test
check "no list: exit 1" test "$status" = 1
check "no list: one line naming the step and the file" one_line_naming "$err" "step 'read package list'" "packages/test.txt"
mv "$work/test.txt" "$tree/toolchain/setup/packages/test.txt"

# An unknown purpose.
run -- "$tree/toolchain/install-deps.sh" build tests
check "unknown purpose: exit 2" test "$status" = 2
check "unknown purpose: one line naming it" one_line_naming "$err" "unknown purpose 'tests'"

# apt-get update fails (stale lists).
lists_stale
lacking="cmake"
run STUB_FAIL=update -- "$tree/toolchain/install-deps.sh" build
check "update fails: exit 1" test "$status" = 1
check "update fails: the line names the step and the command" \
  grep -qF "install-deps: step 'refresh the package lists' failed: \`apt-get update -q\` exited 100" <<<"$(first_line)"
check "update fails: apt's own message follows, indented" grep -qF "    E: Failed to fetch" <<<"$err"
lists_fresh

# apt-get install fails; a missing package's dpkg-query exit 1 must not end the script silently
# (it did: install-hil-deps.sh exited 1 with no message when qemu-system-x86 was missing).
lacking="qemu-system-x86 busybox-static"
run STUB_FAIL=install -- "$tree/toolchain/install-deps.sh" all
check "install fails: exit 1" test "$status" = 1
check "install fails: the line names the step, the packages and the command" \
  grep -qF "install-deps: step 'install hil packages' failed: \`apt-get install -y -q --no-install-recommends qemu-system-x86 busybox-static\` exited 100 (package: qemu-system-x86 busybox-static)" <<<"$(first_line)"
check "install fails: one line says so, after the progress lines" test "$(grep -v '^    ' <<<"$err" | grep -c failed)" = 1

# apt-get install claims success but installs nothing.
lacking="kmod"
run STUB_INSTALL_LIES=1 -- "$tree/toolchain/install-deps.sh" hil
check "install lies: exit 1" test "$status" = 1
check "install lies: the line names the package" grep -qF "step 'install hil packages' failed: \`apt-get install -y -q --no-install-recommends kmod\` succeeded but dpkg does not list kmod as installed (package: kmod)" <<<"$err"

# The HIL guest: install succeeds, then the guest's packages.
lacking="kmod"
run -- "$tree/toolchain/install-deps.sh" hil
check "hil: exit 0 when every step succeeds ($err)" test "$status" = 0
check "hil: the guest's three packages and the kernel downloaded" test "$(grep -c 'apt-get download' "$work/calls")" = 3
check "hil: unpacked into build/hil/root" test -x "$tree/build/hil/root/bin/ip"
lacking=""
run STUB_FAIL=download:can-utils -- "$tree/toolchain/install-deps.sh" hil
check "guest download fails: exit 1" test "$status" = 1
check "guest download fails: the line names the step, the package and the command" \
  grep -qE "^fetch-guest: step 'download the guest's can-utils' failed: \`env -C .*/build/hil/debs apt-get download -q -o APT::Sandbox::User=root can-utils\` exited 100 \(package: can-utils\)$" <<<"$(first_line)"
check "guest download fails: apt's message follows" grep -qF "    E: Can't find a source to download version of 'can-utils'" <<<"$err"
run STUB_FAIL=unpack:iproute2 -- "$tree/toolchain/hil/fetch-guest.sh"
check "guest unpack fails: the line names the step and the package" \
  grep -qE "^fetch-guest: step 'unpack the guest's iproute2' failed: \`dpkg-deb -x .*iproute2_1.0_amd64.deb .*\` exited 2 \(package: iproute2\)$" <<<"$(first_line)"
run STUB_NO_KERNEL=1 -- "$tree/toolchain/hil/fetch-guest.sh"
check "no guest kernel: exit 1" test "$status" = 1
check "no guest kernel: one line naming the step and the command" \
  one_line_naming "$err" "step 'find the guest's kernel' failed" "apt-cache depends linux-image-amd64" "(package: linux-image-amd64)"

# The arm64 root.
run STUB_FAIL=update -- "$tree/toolchain/aarch64/install-sysroot.sh" "$work/aroot"
check "sysroot update fails: exit 1" test "$status" = 1
check "sysroot update fails: the line names the step and the command" \
  grep -qE "^install-sysroot: step 'refresh the arm64 package lists' failed: \`apt-get -o APT::Architecture=arm64 .* update -q\` exited 100$" <<<"$(first_line)"
run STUB_FAIL=download:libnlopt0 -- "$tree/toolchain/aarch64/install-sysroot.sh" "$work/aroot"
check "sysroot download fails: the line names the package" \
  grep -qF "install-sysroot: step 'download arm64 libnlopt0' failed:" <<<"$err"
check "sysroot download fails: one line says so, after the progress line" test "$(unindented)" = 2
run -- "$tree/toolchain/aarch64/install-sysroot.sh" "$work/aroot"
check "sysroot: exit 0 when every step succeeds ($err)" test "$status" = 0
check "sysroot: complete (its stamp)" bash -c "ls '$work/aroot'/.complete.* >/dev/null"

finish
