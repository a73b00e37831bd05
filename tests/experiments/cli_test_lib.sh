# Shared by the command-line tests: sourced, not run. Sets up $kart, $root and a scratch
# $work directory, and gives `fail`, `expect`, `expect_error`, `deterministic` and `finish`.
kart=${KART:?set KART to the kart executable}
root=${KART_SOURCE_DIR:?set KART_SOURCE_DIR to the project root}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect STATUS PATTERN -- COMMAND...: runs the command, checks its exit status and that its
# combined output matches the extended regular expression PATTERN.
expect() {
  local status=$1 pattern=$2
  shift 3
  local out
  out=$("$@" 2>&1)
  local got=$?
  [ "$got" -eq "$status" ] || fail "'$*' exited $got, expected $status: $out"
  echo "$out" | grep -Eq -- "$pattern" || fail "'$*' output lacks /$pattern/: $out"
}

# expect_error MESSAGE -- COMMAND...: the command exits 2 and prints exactly one line,
# "kart: error: MESSAGE" (MESSAGE an extended regular expression matched whole).
expect_error() {
  local pattern=$1
  shift 2
  local out
  out=$("$@" 2>&1)
  local got=$?
  [ "$got" -eq 2 ] || fail "'$*' exited $got, expected 2: $out"
  [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "'$*' printed more than one line: $out"
  printf '%s\n' "$out" | grep -Eqx -- "kart: error: $pattern" ||
    fail "'$*' printed '$out', expected 'kart: error: $pattern'"
}

# deterministic TABLE.csv: a campaign table's columns but the measured solve and wall times.
deterministic() {
  /usr/bin/python3 - "$1" <<'PY'
import csv, sys
timing = {"solve_ms_mean", "solve_ms_p99", "solve_ms_max", "wall_time_s"}
for row in csv.DictReader(open(sys.argv[1])):
    print(",".join(f"{k}={v}" for k, v in row.items() if k not in timing))
PY
}

# finish NAME: the test's exit status and last line.
finish() {
  if [ "$failures" -gt 0 ]; then
    echo "$failures failure(s)"
    exit 1
  fi
  echo "$1: all checks passed"
}
