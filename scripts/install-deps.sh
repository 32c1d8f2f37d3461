#!/usr/bin/env bash
# Installs, from Debian's packages, whatever cadapt needs that this machine does not have yet.
# Idempotent: does nothing (and needs no network) when everything is there.
set -euo pipefail
packages=(build-essential cmake pkg-config libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev
          libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox libmujoco-dev libcomedi-dev
          clang libclang-rt-14-dev clang-format ccache liburdfdom-dev liborocos-kdl-dev libnlopt-dev
          coinor-libipopt-dev libtinyxml2-dev
          pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-distributed
          libjs-dygraphs libjs-three chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null; then
    echo "install-deps: not root and no sudo: install as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
