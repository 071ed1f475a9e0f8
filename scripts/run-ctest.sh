# Sourced by scripts/test.sh and scripts/sanitize.sh (needs $jobs).
# CTest with its log kept; then the number of cases CTest reports as Skipped
# (real data or an optional tool absent: tests/support/skip.hpp), also when
# some failed. Returns CTest's status.
run_ctest() {
  local dir="$1"
  local status=0
  ctest --test-dir "$dir" --output-on-failure -j "$jobs" 2>&1 | tee "$dir/ctest.log" || status=$?
  echo "skipped: $(grep -c '(Skipped)$' "$dir/ctest.log" || true) (in $dir; listed above under 'The following tests did not run')"
  return "$status"
}
