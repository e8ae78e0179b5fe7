#!/usr/bin/env bash
# erm-model end to end: the paper's calibration test vector, fits of synthetic samples, the
# detector replay, and one-line errors with non-zero exit for bad input.
# usage: test_erm_model.sh BIN_DIR
set -u
bin="$1/erm-model"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passes=0

# expect CODE PATTERN -- command...: exit status CODE and output (stdout+stderr) matching PATTERN.
expect() {
  local code="$1" pattern="$2"
  shift 3
  local out status
  out=$("$@" 2>&1)
  status=$?
  if [ "$status" -ne "$code" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> exit $status (want $code), output:"
    echo "$out" | head -n 5
    failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}
# The same, and the error must be a single line.
expect_one_line_error() {
  local code="$1" pattern="$2"
  shift 3
  local lines
  lines=$("$@" 2>&1 >/dev/null | wc -l)
  if [ "$lines" -ne 1 ]; then
    echo "FAIL: $* printed $lines lines on stderr, want 1"
    failures=$((failures + 1))
  fi
  expect "$code" "$pattern" -- "$@"
}

paper="c=16.926,d=1.115,loc=-0.103,scale=25.985"

# The paper's test vector: ULe = 35.65.
expect 0 '"ule": 35\.65[0-9]*' -- "$bin" calibrate --dist burr3 --params "$paper" --rho 0.995 --json
ule=$("$bin" calibrate --dist burr3 --params "$paper" --rho 0.995 --json | sed -n 's/.*"ule": \([0-9.]*\).*/\1/p')
awk -v u="$ule" 'BEGIN { exit !(u > 35.64 && u < 35.66) }' || { echo "FAIL: ule $ule not 35.65 +- 0.01"; failures=$((failures + 1)); }
expect 0 '"params": \{' -- "$bin" calibrate --dist burr3 --params "$paper" --json
expect 0 'ULe +35\.65' -- "$bin" calibrate --dist burr3 --params "$paper"

# Fit a seeded synthetic sample of the paper's distribution: the fitted ULe lands near 35.65.
"$bin" sample --dist burr3 --params "$paper" --n 5000 --seed 3 --out "$work/nominal.txt"
for dist in burr3 auto; do
  fitted=$("$bin" calibrate --errors "$work/nominal.txt" --dist $dist --json | sed -n 's/.*"ule": \([0-9.]*\).*/\1/p')
  # n = 5000: the 99.5% quantile's standard error is ~0.15 here; allow 4 of them.
  awk -v u="$fitted" 'BEGIN { exit !(u > 35.05 && u < 36.25) }' || { echo "FAIL: $dist fit ule '$fitted'"; failures=$((failures + 1)); }
done
expect 0 '"dist": "empirical"' -- "$bin" calibrate --errors "$work/nominal.txt" --dist empirical --json
expect 0 '"loglik": -[0-9]' -- "$bin" calibrate --errors "$work/nominal.txt" --dist burr3 --params "$paper" --json

# CSV column input.
{ echo "tick,error"; awk '{ print NR "," $1 }' "$work/nominal.txt"; } > "$work/nominal.csv"
expect 0 '"n": 5000' -- "$bin" calibrate --errors "$work/nominal.csv" --column error --dist lognorm --json

# Detector replay: flat errors never fire; a ramp fires (see the unit tests for the arithmetic).
for i in $(seq 1 30); do echo 30; done > "$work/flat.txt"
awk 'BEGIN { for (i = 1; i <= 15; ++i) print 30 + 0.25 * i }' > "$work/ramp.txt"
expect 0 '"first_fire_tick": null' -- "$bin" detect --errors "$work/flat.txt" --ule 35 --json
expect 0 '"first_fire_tick": 15' -- "$bin" detect --errors "$work/ramp.txt" --ule 34.9 --json
expect 0 'no emergency detected' -- "$bin" detect --errors "$work/ramp.txt" --ule 35.1

# Bad input: one line on stderr naming the problem, non-zero exit.
printf '30\n31\nabc\n' > "$work/bad.txt"
: > "$work/empty.txt"
expect_one_line_error 1 'bad\.txt:3: not a number' -- "$bin" calibrate --errors "$work/bad.txt"
expect_one_line_error 1 'empty\.txt: no values' -- "$bin" calibrate --errors "$work/empty.txt"
# e_t's domain, [0, 12288]: a value beyond it is refused by line, in calibrate and in detect, the
# value echoed as written (not as a 300-digit number).
printf '10\n12\n1e300\n' >"$work/huge.txt"
expect_one_line_error 1 "huge\.txt:3: must be in \[0, 12288\], got '1e300'" -- "$bin" calibrate --errors "$work/huge.txt"
expect_one_line_error 1 "huge\.txt:3: must be in \[0, 12288\], got '1e300'" -- "$bin" detect --errors "$work/huge.txt" --ule 35
expect_one_line_error 1 'missing\.txt: cannot open' -- "$bin" calibrate --errors "$work/missing.txt"
expect_one_line_error 2 'rho: must be in \(0, 1\)' -- "$bin" calibrate --errors "$work/nominal.txt" --rho 1.5
expect_one_line_error 2 'rho: expected a number' -- "$bin" calibrate --errors "$work/nominal.txt" --rho x
expect_one_line_error 2 'scale must be > 0' -- "$bin" calibrate --dist burr3 --params c=16.9,d=1.1,loc=0,scale=-2
expect_one_line_error 2 'c must be > 0' -- "$bin" calibrate --dist burr3 --params c=0,d=1.1,loc=0,scale=2
expect_one_line_error 2 'missing d' -- "$bin" calibrate --dist burr3 --params c=16.9,loc=0,scale=2
expect_one_line_error 2 "'s' is not a parameter of burr3" -- "$bin" calibrate --dist burr3 --params s=1,c=1,d=1,loc=0,scale=1
expect_one_line_error 2 'params needs --dist' -- "$bin" calibrate --params "$paper"
expect_one_line_error 2 "dist: expected" -- "$bin" calibrate --errors "$work/nominal.txt" --dist weibull
expect_one_line_error 1 "no column 'err'" -- "$bin" calibrate --errors "$work/nominal.csv" --column err
expect_one_line_error 2 'confirm: expected an integer in \[1, 7\]' -- "$bin" detect --errors "$work/flat.txt" --ule 35 --confirm 9
expect_one_line_error 2 'missing --ule' -- "$bin" detect --errors "$work/flat.txt"
expect_one_line_error 2 "unknown command" -- "$bin" fly
# Bad input (issue 18): negative errors, directories, endless and huge files, long values.
printf '30\n-2.5\n31\n' > "$work/negative.txt"
expect_one_line_error 1 'negative\.txt:2: must be in \[0, 12288\], got .-2\.5.' -- "$bin" calibrate --errors "$work/negative.txt" --dist lognorm
expect_one_line_error 1 'negative\.txt:2: must be in \[0, 12288\]' -- "$bin" detect --errors "$work/negative.txt" --ule 35
expect_one_line_error 2 "ule: must be in \[0, 12288\], got '-1'" -- "$bin" detect --errors "$work/flat.txt" --ule -1
mkdir -p "$work/adir"
expect_one_line_error 1 'adir: is a directory' -- "$bin" calibrate --errors "$work/adir"
expect_one_line_error 1 '/dev/zero: not a regular file' -- bash -c "ulimit -v 2000000; timeout 20 '$bin' calibrate --errors /dev/zero"
truncate -s 2147483649 "$work/huge.txt"  # sparse: 2 GiB + 1 byte of nothing
expect_one_line_error 1 'huge\.txt: 2147483649 bytes, over the limit' -- bash -c "ulimit -v 2000000; timeout 20 '$bin' calibrate --errors '$work/huge.txt'"
{ echo 30; head -c 50000 /dev/zero | tr '\0' x; echo; } > "$work/long_value.txt"
out=$("$bin" calibrate --errors "$work/long_value.txt" 2>&1 >/dev/null)
if [ "${#out}" -gt 300 ] || ! grep -q "long_value.txt:2: not a number: 'xxx.*…'" <<<"$out"; then
  echo "FAIL: a long value is echoed whole (${#out} characters)"; failures=$((failures + 1))
else passes=$((passes + 1)); fi
{ echo 30; head -c 1000000 /dev/zero | tr '\0' x; echo; } > "$work/long_line.txt"
expect_one_line_error 1 'long_line\.txt:2: line longer than 65536 bytes' -- "$bin" calibrate --errors "$work/long_line.txt"
printf '\xef\xbb\xbf30\n31\n32\n33\n' > "$work/bom.txt"
expect 0 '"n": 4' -- "$bin" calibrate --errors "$work/bom.txt" --dist lognorm --json

# A million values fit in seconds (it took minutes: every one of ~2,600 evaluations of the search
# read the whole sample), with a progress bar on stderr.
"$bin" sample --dist burr3 --params "$paper" --n 1000000 --seed 5 --out "$work/million.txt"
start=$(date +%s)
fitted=$(timeout 60 "$bin" calibrate --errors "$work/million.txt" --dist burr3 --json 2>"$work/calibrate.log" | sed -n 's/.*"ule": \([0-9.]*\).*/\1/p')
took=$(( $(date +%s) - start ))
awk -v u="$fitted" 'BEGIN { exit !(u > 35.4 && u < 35.9) }' || { echo "FAIL: 10^6 values: ule '$fitted' after $took s"; failures=$((failures + 1)); }
grep -q 'calibrate burr3 n=1000000 \[####################\] 100%' "$work/calibrate.log" || { echo "FAIL: no progress bar"; failures=$((failures + 1)); }

expect 0 'usage: erm-model calibrate' -- "$bin" calibrate --help
expect 0 'commands:' -- "$bin" --help

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
