# Shared by the CLI test scripts (sourced): a temporary folder removed on exit, a failure flag, and checks.
set -u
tmp=$(mktemp -d)
bg_pids=()  # background runs a script started: killed on exit, stopped ones included
cleanup() {
  local p
  for p in "${bg_pids[@]}"; do kill -9 "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail=0
check() {  # check <name> <condition...>: ok when the command succeeds; returns 1 after a FAIL
  local name=$1; shift
  if "$@"; then echo "ok   $name"; else echo "FAIL $name"; fail=1; return 1; fi
}
expect3() {  # expect3 <name> <substring> -- command...: exit code 3 and one line containing the substring
  local name=$1 want=$2; shift 3
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [[ $rc -ne 3 || $out != *"$want"* || $(wc -l <<<"$out") -ne 1 ]]; then
    echo "FAIL $name: exit $rc, output:"; echo "$out"; fail=1
  else echo "ok   $name"; fi
}
wait_stopped() {  # wait_stopped <pid>: until the process stops itself (SIO_TEST_PAUSE_AFTER_BATCHES); 1 if it ended
  local state
  for _ in $(seq 1 3000); do
    state=$(ps -o stat= -p "$1" 2>/dev/null) || return 1
    [[ $state == T* ]] && return 0
    [[ $state == Z* ]] && return 1
    sleep 0.1
  done
  return 1
}
batches() {  # batches <run folder>: how many batch files lanes/ holds
  find "$1/lanes" -maxdepth 1 -name 'b[0-9][0-9][0-9][0-9][0-9][0-9].bin' 2>/dev/null | wc -l
}
flip_byte() {  # flip_byte <file> <offset>: the byte at offset XOR 0xff, in place
  local v
  v=$(od -An -tu1 -j "$2" -N1 "$1" | tr -d ' ')
  printf "\\$(printf '%03o' $((v ^ 255)))" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none
}
oracle_town() {  # oracle_town <bin>: the demo town in $tmp/demo, args=(its oracle run's inputs), its whole run in $tmp/full
  "$1" demo --oracle --out "$tmp/demo" > /dev/null 2>&1 || { echo "FAIL demo --oracle"; exit 1; }
  local w=$tmp/demo/world
  args=(--oracle --osm "$w/roads.osm" --imagery "$w/imagery.tif" --ground-truth "$w/map.geojson")
  "$1" run "${args[@]}" --out "$tmp/full" > /dev/null 2>&1; check "whole run" test $? -eq 0
}
