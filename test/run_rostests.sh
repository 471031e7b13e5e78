#!/usr/bin/env bash
# Run every rostest in test/rostest/ (each .test has its own time-limit) and summarise.
# Expects the devel space to be sourced (the Makefile's test-ros target does it).
# `rostest --text` exits 0 even when a test inside fails ("overall test result is not accurate
# when --text is enabled"), so a test passes only when rostest exits 0 AND its summary says
# SUCCESS with no failure or error.
set -u
cd "$(dirname "$0")/.."
passed=0; failed=0; failures=()
shopt -s nullglob
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for t in test/rostest/*.test; do
  echo "== rostest $t"
  rostest --text "$t" 2>&1 | tee "$log"
  rc=${PIPESTATUS[0]}
  if [ "$rc" -eq 0 ] && grep -q 'RESULT: SUCCESS' "$log" && ! grep -q 'RESULT: FAIL' "$log"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1)); failures+=("$t")
  fi
done
echo "rostest: $passed passed, $failed failed"
for f in "${failures[@]}"; do echo "  FAILED: $f"; done
[ "$failed" -eq 0 ]
