#!/usr/bin/env bash
# Installs the Debian 12 packages that medial needs to build, test and benchmark
# (with --fuzz: and to fuzz).
# Idempotent: does nothing when every package is present. Without root (and without
# password-less sudo) it prints the exact apt command to run instead, and fails.
set -euo pipefail

packages=(
  build-essential cmake
  libembree-dev libtbb-dev
  libcli11-dev nlohmann-json3-dev libopenvdb-dev libboost-iostreams-dev libboost-dev
  zlib1g-dev
  libgtest-dev libbenchmark-dev
  # bench/shrinking_ball.cpp only: the shrinking-ball peer's k-d tree (header-only).
  libnanoflann-dev
  python3 python3-numpy
  # The Python module (docs/python.md) and its tests; batch runs on a Dask cluster
  # (docs/datasets.md).
  pybind11-dev python3-pybind11 python3-dev python3-venv python3-setuptools python3-wheel
  python3-pytest python3-tqdm python3-dask python3-distributed
  # VTK's own readers check the .vtp and PLY outputs (tests/python/test_third_party_readers.py).
  python3-vtk9
  # `medial view` inlines three.js r111 into its pages (docs/viewer.md): embedded at build time.
  libjs-three
  # Tests only: the viewer's page in headless Chromium (tests/python/test_viewer.py skips
  # without it). bench/figures.py also screenshots with it and shrinks the PNGs with PIL.
  chromium python3-pil
  # Tests only: MeshLab (under a virtual X server) and meshio read the outputs back
  # (tests/python/test_third_party_readers.py).
  meshlab xvfb xauth python3-meshio
)
# `make fuzz` only (scripts/fuzz.sh calls `install-deps.sh --fuzz`): libFuzzer comes with clang.
# `make test` and `make sanitize` build with GCC and need neither.
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang-14 libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "medial: installing Debian packages: ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
  sudo apt-get update -q
  sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "medial: root is needed to install packages. Run:" >&2
  echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi
