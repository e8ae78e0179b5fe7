# Sourced by the set-up scripts (install-deps.sh, hil/fetch-guest.sh, aarch64/install-sysroot.sh).
# Every failure ends the script with one line on stderr naming the step, the package and the
# command that failed, then the command's last output lines, indented:
#   install-deps: step 'install build packages' failed: `apt-get install -y ... cmake` exited 100 (package: cmake)
# Set setup_name before sourcing (the prefix of every line).
#
# The test suite drives the failure paths with stand-ins for apt-get and dpkg-query on PATH
# (tests/setup); ERM_APT_LISTS moves the package lists' freshness check there.

setup_name=${setup_name:-setup}
apt_lists=${ERM_APT_LISTS:-/var/lib/apt/lists}
setup_log=$(mktemp "${TMPDIR:-/tmp}/erm-setup.XXXXXX")
trap 'rm -f "$setup_log"' EXIT

# fail STEP PACKAGES MESSAGE: the one line, then exit 1.
fail() {
  echo "$setup_name: step '$1' failed: $3${2:+ (package: $2)}" >&2
  exit 1
}

# step STEP PACKAGES COMMAND...: runs COMMAND with its output kept; on failure, fail() with the
# command line and exit status, followed by the output's last 15 lines.
step() {
  local name=$1 packages=$2 rc=0
  shift 2
  "$@" >"$setup_log" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "$setup_name: step '$name' failed: \`$*\` exited $rc${packages:+ (package: $packages)}" >&2
    tail -n 15 "$setup_log" | sed 's/^/    /' >&2
    exit 1
  fi
}

# read_list FILE: the package names of a list (one per line, '# why' after it).
read_list() {
  [ -r "$1" ] || fail "read package list" "" "cannot read $1"
  sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' "$1"
}

# is_installed PACKAGE: dpkg knows it as installed. (dpkg-query exits 1 for an unknown package:
# that is an answer here, not an error.)
is_installed() {
  local status
  status=$(dpkg-query -W -f='${Status}' "$1" 2>/dev/null) || return 1
  [ "$status" = "install ok installed" ]
}

# refresh_lists: apt-get update, when the package lists are absent or older than a day.
refresh_lists() {
  if [ -z "$(find "$apt_lists" -maxdepth 1 -name '*Packages*' -mtime -1 2>/dev/null | head -n 1)" ]; then
    step "refresh the package lists" "" apt-get update -q
  fi
}

# install_packages STEP PACKAGE...: installs those not installed yet (as root), and checks that
# each is installed afterwards.
install_packages() {
  local name=$1 p
  shift
  local missing=()
  for p in "$@"; do is_installed "$p" || missing+=("$p"); done
  [ ${#missing[@]} -gt 0 ] || return 0
  local cmd=(apt-get install -y -q --no-install-recommends "${missing[@]}")
  if [ "$(id -u)" -ne 0 ]; then
    fail "$name" "${missing[*]}" "not root; as root run: apt-get update && ${cmd[*]}"
  fi
  echo "$setup_name: $name: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  refresh_lists
  step "$name" "${missing[*]}" "${cmd[@]}"
  for p in "${missing[@]}"; do
    is_installed "$p" || fail "$name" "$p" "\`${cmd[*]}\` succeeded but dpkg does not list $p as installed"
  done
}

# download_deb STEP DIR PACKAGE [APT_OPTION...]: PACKAGE's .deb into DIR unless one is there;
# its path in $deb.
download_deb() {
  local name=$1 dir=$2 package=$3
  shift 3
  deb=$(find "$dir" -maxdepth 1 -name "${package}_*.deb" | head -n 1)
  if [ -z "$deb" ]; then
    # As root, apt's sandbox user cannot write to DIR: download as root.
    step "$name" "$package" env -C "$dir" apt-get download -q -o APT::Sandbox::User=root "$@" "$package"
    deb=$(find "$dir" -maxdepth 1 -name "${package}_*.deb" | head -n 1)
    [ -n "$deb" ] || fail "$name" "$package" "\`apt-get download $package\` gave no .deb in $dir"
  fi
}
