# Shared by the CLI end-to-end scripts (source it after `set -u`): pass/fail counting, the
# one-line-error check, and the closing summary whose status is the script's.
failures=0
passes=0
check() {  # check DESCRIPTION COMMAND...: the command must succeed
  local what="$1"
  shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $what"; failures=$((failures + 1)); fi
}
one_line_naming() {  # one_line_naming MESSAGE WORD...: one line, containing every WORD
  local message="$1"
  shift
  [ "$(wc -l <<<"$message")" -eq 1 ] || return 1
  for word in "$@"; do grep -qF -- "$word" <<<"$message" || return 1; done
}
full_device() {  # full_device PATH: a node like /dev/full (every write fails: a full disk); false if not root
  mknod "$1" c 1 7 2>/dev/null
}
line_length() {  # line_length TEXT: the length of its longest line
  awk '{ if (length($0) > n) n = length($0) } END { print n + 0 }' <<<"$1"
}
lacks() {  # lacks TEXT WORD: TEXT does not contain WORD
  ! grep -qF -- "$2" <<<"$1"
}
finish() {  # prints the counts; exit status 0 only if nothing failed
  echo "$passes passed, $failures failed"
  [ "$failures" -eq 0 ]
}
