#!/usr/bin/env bash
# Sets up (Debian packages), builds and runs every test on the Vulkan device the runtime picks
# (lavapipe on a machine without a GPU), with the Khronos validation layer on: any validation error fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSIO_WERROR=ON >/dev/null
cmake --build build -j"$(nproc)"
export SIO_VK_VALIDATION=${SIO_VK_VALIDATION:-1}
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900 "$@"
# The readers' fuzz harnesses (clang, ASan, UBSan; their own build-fuzz folder), SIO_FUZZ_SECONDS each (default
# 30, two at a time: about 4 minutes on 2 cores); 0 skips them. A crash fails the script (tests/fuzz/run.sh).
if [[ "${SIO_FUZZ_SECONDS:-30}" != 0 ]]; then
  bash tests/fuzz/run.sh "${SIO_FUZZ_SECONDS:-30}"
fi
