# Shared by the CLI test scripts (sourced): a temporary folder removed on exit, a failure flag, and checks.
set -u
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check <name> <condition...>: ok when the command succeeds
  local name=$1; shift
  if "$@"; then echo "ok   $name"; else echo "FAIL $name"; fail=1; fi
}
expect3() {  # expect3 <name> <substring> -- command...: exit code 3 and one line containing the substring
  local name=$1 want=$2; shift 3
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [[ $rc -ne 3 || $out != *"$want"* || $(wc -l <<<"$out") -ne 1 ]]; then
    echo "FAIL $name: exit $rc, output:"; echo "$out"; fail=1
  else echo "ok   $name"; fi
}
