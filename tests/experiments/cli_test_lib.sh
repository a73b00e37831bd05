# Shared by the command-line tests: sourced, not run. Sets up $kart, $root and a scratch
# $work directory, and gives `fail`, `expect` and `finish`.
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

# finish NAME: the test's exit status and last line.
finish() {
  if [ "$failures" -gt 0 ]; then
    echo "$failures failure(s)"
    exit 1
  fi
  echo "$1: all checks passed"
}
