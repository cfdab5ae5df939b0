#!/usr/bin/env bash
# Installs, by name with apt-get, the Debian 12 packages stc needs to build, test and check.
# Idempotent: asks dpkg first and calls apt-get (update + install) only for what is missing,
# so a second run takes well under a second. Uses sudo only when not root and sudo exists.
set -euo pipefail

packages=(
  # build
  cmake g++ make pkg-config
  # dependencies: Exodus II (linked statically), serial netCDF, HDF5, doctest
  libexodusii-dev libnetcdf-dev libhdf5-dev doctest-dev
  # checks of written files: ncdump, Debian's python3 with netCDF4, numpy, meshio, matplotlib
  netcdf-bin python3 python3-netcdf4 python3-numpy python3-meshio python3-matplotlib
  # ParaView's Exodus reader for tests/readers/check_paraview.py: pvpython, run under xvfb-run
  # with xauth, which xvfb-run needs (about 950 MB installed, 2.5 minutes on Debian 12)
  paraview xvfb xauth
  # sanitizers and fuzzers (clang's libFuzzer runtime), memory checks
  clang libclang-rt-14-dev valgrind
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup.sh: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup.sh: installing ${missing[*]}"
if ! command -v apt-get >/dev/null 2>&1; then
  echo "setup.sh: apt-get not found; install these Debian 12 packages by other means: ${missing[*]}" >&2
  exit 1
fi
as_root=()
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    as_root=(sudo)
  else
    echo "setup.sh: not root and no sudo; run as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
echo "setup.sh: done"
