#!/usr/bin/env bash
# Installs every Debian 12 package that the build, the tests and the main job need.
# Skips packages that are already installed; needs root (or sudo) only when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  # Vulkan: loader, headers, the lavapipe software driver, shader compiler, validation
  mesa-vulkan-drivers libvulkan-dev glslang-tools spirv-tools vulkan-validationlayers vulkan-tools
  # numerics, imagery, geodesy, OSM
  libeigen3-dev libopencv-dev libgdal-dev libgeographiclib-dev
  libosmium2-dev libprotozero-dev libbz2-dev zlib1g-dev libexpat1-dev
  nlohmann-json3-dev libcli11-dev
  # training (tools/train; optional at build time)
  libtorch-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # a one-node Slurm cluster for the shard tests (tests/tools/cli_slurm_test.sh: munged, slurmctld, slurmd, sbatch)
  munge slurm-wlm slurm-client
  # the run folder's map viewer (Leaflet, embedded at build time) and its browser test (headless Chromium)
  libjs-leaflet chromium-headless-shell
  # fuzz harnesses (tests/fuzz): clang 14 with libFuzzer, ASan and UBSan runtimes
  clang libclang-rt-14-dev
  # the layout check (CTest format, .clang-format)
  clang-format-14
  # reference baselines (benchmarks only)
  python3-sklearn python3-scipy python3-numpy
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
