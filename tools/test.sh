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
