#!/usr/bin/env bash
# The scripts that need ../shared/data report a skip (exit 77, SKIP_RETURN_CODE in CMakeLists.txt) when it is
# absent, so CTest never counts a test that did not run as passed.
bin=$1
here=$(dirname "$0")
source "$here/cli_lib.sh"
for s in cli_run_test.sh cli_inputs_test.sh; do
  out=$(bash "$here/$s" "$bin" "$tmp/no-shared" 2>&1); rc=$?
  check "$s without ../shared/data: exit 77 (got $rc)" test $rc -eq 77
  check "$s without ../shared/data: says it skipped" grep -q "^skipped: " <<<"$out"
done
exit $fail
