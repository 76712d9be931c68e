#!/usr/bin/env bash
# sio-mapper devices: lists the device; wrong index and missing driver give one-line errors and exit code 4;
# bench --fp16-weights on the cpu kernel family is a one-line input error (exit 3).
set -u
bin=$1
fail=0
expect() {  # expect <name> <want-rc> <want-substring> -- command...
  local name=$1 want_rc=$2 want=$3; shift 4
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [[ $rc -ne $want_rc ]]; then echo "FAIL $name: exit $rc, want $want_rc"; echo "$out"; fail=1; return; fi
  if [[ -n $want && $out != *"$want"* ]]; then echo "FAIL $name: output lacks '$want'"; echo "$out"; fail=1; return; fi
  echo "ok   $name"
}
expect "lists devices" 0 "chosen: " -- "$bin" devices
expect "help" 0 "Exit codes" -- "$bin" --help
expect "help: exit 4 is the device" 0 "4 no usable Vulkan device" -- "$bin" --help
expect "help: exit 1 is an internal error" 0 "1 an internal or unexpected error" -- "$bin" --help
expect "no subcommand" 2 "" -- "$bin"
expect "unknown flag" 2 "" -- "$bin" devices --no-such-flag
expect "wrong index" 4 "out of range" -- "$bin" --device 99 devices
expect "wrong name" 4 "no Vulkan device name contains" -- "$bin" --device no-such-gpu devices
expect "env index" 4 "out of range" -- env SIO_VK_DEVICE=42 "$bin" devices
expect "no driver" 4 "mesa-vulkan-drivers" -- env VK_ICD_FILENAMES=/nonexistent.json VK_DRIVER_FILES=/nonexistent.json "$bin" devices
# fp16 weights are for the gpu kernel family: refused where the device runs the cpu one, before any output.
expect "fp16 on cpu kernels" 3 "needs the gpu kernel family" -- "$bin" bench --kernels cpu --fp16-weights --batches 1 --reps 1
lines=$("$bin" bench --kernels cpu --fp16-weights --batches 1 --reps 1 2>&1 | wc -l)
if [[ $lines -ne 1 ]]; then echo "FAIL fp16 refusal is $lines lines"; fail=1; else echo "ok   fp16 refusal is one line"; fi
# The error is one line.
lines=$(env VK_ICD_FILENAMES=/nonexistent.json VK_DRIVER_FILES=/nonexistent.json "$bin" devices 2>&1 | wc -l)
if [[ $lines -ne 1 ]]; then echo "FAIL no-driver message is $lines lines"; fail=1; else echo "ok   one-line error"; fi
exit $fail
