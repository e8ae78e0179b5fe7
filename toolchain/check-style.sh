#!/usr/bin/env bash
# Checks the C++ sources against .clang-format (and, with --tidy, .clang-tidy). Read-only: it
# never rewrites a file. By default it checks the files changed relative to a base: the working
# tree (staged, unstaged and new files) and the commits since `git merge-base HEAD origin/main`
# (just the working tree when there is no origin/main). --all checks every C++ file in git.
# Exit status: 0 clean, 1 offending files, 2 usage error or a missing tool / build tree.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: toolchain/check-style.sh [--all] [--base REF] [--tidy] [--build-dir DIR] [--diff] [FILE...]

Checks C++ files (*.cpp *.hpp *.ipp) with `clang-format --dry-run -Werror` (.clang-format at the
top of the tree) and prints one line per file that would be reformatted, then a summary.

  (no option)      files changed in the working tree and in the commits since
                   `git merge-base HEAD origin/main` (working tree only without origin/main)
  --all            every C++ file git knows of (tracked, plus new files not ignored)
  --base REF       compare against REF instead of the merge-base with origin/main
  FILE...          check exactly these files
  --diff           also print what clang-format would change (a diff per file)
  --tidy           also run clang-tidy (.clang-tidy) on the selected .cpp files; slow: about
                   10 s a file on two cores
  --build-dir DIR  build tree holding compile_commands.json, for --tidy (default build/release)
  --no-format      skip the clang-format check (with --tidy: clang-tidy only)
  -h, --help       this text

Tools: $CLANG_FORMAT (default clang-format) and $CLANG_TIDY (default clang-tidy), version 14
(Debian packages clang-format and clang-tidy). To reformat a file it lists: clang-format -i FILE.
Exit status: 0 clean, 1 offending files, 2 usage error or a missing tool or build tree.
EOF
}

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

mode=changed base="" tidy=0 format=1 show_diff=0 build_dir=build/release
files=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --all) mode=all ;;
    --base) [ $# -ge 2 ] || { echo "check-style: --base needs a REF" >&2; exit 2; }; base="$2"; shift ;;
    --tidy) tidy=1 ;;
    --no-format) format=0 ;;
    --diff) show_diff=1 ;;
    --build-dir) [ $# -ge 2 ] || { echo "check-style: --build-dir needs a DIR" >&2; exit 2; }; build_dir="$2"; shift ;;
    --) shift; files+=("$@"); break ;;
    -*) echo "check-style: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) files+=("$1") ;;
  esac
  shift
done
[ ${#files[@]} -gt 0 ] && mode=given

clang_format="${CLANG_FORMAT:-clang-format}"
clang_tidy="${CLANG_TIDY:-clang-tidy}"
if [ "$format" -eq 1 ] && ! command -v "$clang_format" >/dev/null 2>&1; then
  echo "check-style: $clang_format not found (Debian package clang-format; toolchain/install-deps.sh test)" >&2
  exit 2
fi
if [ "$tidy" -eq 1 ] && ! command -v "$clang_tidy" >/dev/null 2>&1; then
  echo "check-style: $clang_tidy not found (Debian package clang-tidy)" >&2
  exit 2
fi
if [ "$format" -eq 1 ]; then
  # The layout differs slightly between clang-format versions; .clang-format is tuned for 14.
  v="$("$clang_format" --version | sed -n 's/.*version \([0-9]*\).*/\1/p')"
  [ "$v" = 14 ] || echo "check-style: note: $clang_format is version ${v:-?}, .clang-format is tuned for 14" >&2
fi

is_cxx() { case "$1" in *.cpp|*.hpp|*.ipp) return 0 ;; *) return 1 ;; esac; }

# The files to check, one per line, existing ones only (a deleted or moved-away path is skipped).
select_files() {
  case "$mode" in
    given) printf '%s\n' "${files[@]}" ;;
    all) git ls-files --cached --others --exclude-standard ;;
    changed)
      git diff --name-only --diff-filter=d "$ref" --   # commits since ref + staged + unstaged
      git ls-files --others --exclude-standard         # new files
      ;;
  esac | sort -u | while IFS= read -r f; do
    if is_cxx "$f" && [ -f "$f" ]; then
      case "$f" in build/*|build-*/*) ;; *) printf '%s\n' "$f" ;; esac
    fi
  done
}

git rev-parse --git-dir >/dev/null 2>&1 || { echo "check-style: $root is not a git work tree" >&2; exit 2; }
ref=""
if [ "$mode" = changed ]; then
  ref="$base"
  if [ -z "$ref" ] && git rev-parse -q --verify origin/main >/dev/null; then
    ref="$(git merge-base HEAD origin/main)"
  fi
  [ -n "$ref" ] || ref=HEAD
  git rev-parse -q --verify "$ref^{commit}" >/dev/null || { echo "check-style: unknown base '$ref'" >&2; exit 2; }
fi

mapfile -t selected < <(select_files)
what="changed "; [ "$mode" = all ] && what=""; [ "$mode" = given ] && what="given "
if [ ${#selected[@]} -eq 0 ]; then
  echo "check-style: no ${what}C++ files to check"
  exit 0
fi

status=0

if [ "$format" -eq 1 ]; then
  bad=0
  for f in "${selected[@]}"; do
    # One -Wclang-format-violations diagnostic per replacement; errors (e.g. a bad
    # .clang-format) also count as a failure.
    if ! out="$("$clang_format" --dry-run -Werror "$f" 2>&1)"; then
      n="$(grep -c 'clang-format-violations' <<<"$out" || true)"
      if [ "$n" -gt 0 ]; then
        echo "needs clang-format: $f ($n replacements)"
        [ "$show_diff" -eq 0 ] || "$clang_format" "$f" | diff -u "$f" - --label "$f" --label "$f (formatted)" || true
      else
        echo "clang-format failed: $f: $(head -n 1 <<<"$out")"
      fi
      bad=$((bad + 1))
    fi
  done
  if [ "$bad" -gt 0 ]; then
    echo "check-style: $bad of ${#selected[@]} ${what}C++ files need clang-format (clang-format -i FILE, version 14)"
    status=1
  else
    echo "check-style: ${#selected[@]} ${what}C++ files formatted"
  fi
fi

if [ "$tidy" -eq 1 ]; then
  if [ ! -f "$build_dir/compile_commands.json" ]; then
    echo "check-style: $build_dir/compile_commands.json not found (configure that tree first, e.g. cmake --preset release)" >&2
    exit 2
  fi
  tidy_files=()
  for f in "${selected[@]}"; do case "$f" in *.cpp) tidy_files+=("$f") ;; esac; done
  bad=0
  for f in "${tidy_files[@]}"; do
    # The compile commands are GCC's: clang does not know some of its warning options.
    if ! out="$("$clang_tidy" -p "$build_dir" --quiet --warnings-as-errors='*' \
                --extra-arg=-Wno-unknown-warning-option "$f" 2>/dev/null)"; then
      n="$(grep -cE '^[^ ].*:[0-9]+:[0-9]+: (warning|error):' <<<"$out" || true)"
      echo "clang-tidy: $f ($n findings)"
      grep -E '^[^ ].*:[0-9]+:[0-9]+: (warning|error):' <<<"$out" | sed "s|^$root/||; s/^/  /" || true
      bad=$((bad + 1))
    fi
  done
  if [ "$bad" -gt 0 ]; then
    echo "check-style: clang-tidy found issues in $bad of ${#tidy_files[@]} ${what}.cpp files"
    status=1
  else
    echo "check-style: clang-tidy clean on ${#tidy_files[@]} ${what}.cpp files"
  fi
fi

exit "$status"
