#!/usr/bin/env bash
# Installs every Debian package hapfem needs to build, test and run, and nothing else.
# Idempotent: checks each package first and calls apt-get only for what is missing.
# Usage: scripts/install-deps.sh   (as root, or with sudo available)
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build pkg-config clang-format
  clang libclang-rt-14-dev                  # the libFuzzer targets (scripts/fuzz.sh)
  # libraries (headers come from the -dev packages)
  libeigen3-dev       # dense/sparse linear algebra
  libasio-dev         # standalone Asio (networking)
  libflatbuffers-dev flatbuffers-compiler   # wire format + flatc
  libspdlog-dev libfmt-dev                  # logging
  libgtest-dev libgmock-dev                 # tests
  libbenchmark-dev                          # micro-benchmarks
  libtomlplusplus-dev                       # scene and daemon config
  libcli11-dev                              # command-line flags
  nlohmann-json3-dev                        # the tools' JSON output
  libmetis-dev                              # graph partitioning
  libgmsh-dev                               # hapfem-mesh: surfaces filled with tetrahedra
  libassimp-dev                             # hapfem-mesh: STL, OBJ, PLY surfaces read
  libsuitesparse-dev                        # CHOLMOD sparse Cholesky
  libsodium-dev                             # keyed MACs of the handshake cookies
  libsystemd-dev                            # sd_notify: READY and WATCHDOG under systemd
  libglfw3-dev libpng-dev                   # hapfem-view: window + OpenGL, PNG screenshots
  xvfb xauth libgl1-mesa-dri libglx-mesa0   # hapfem-view headless (tests): X server, Mesa's GL
  python3-matplotlib                        # plots of the benchmark figures (/usr/bin/python3)
  python3-flatbuffers python3-numpy python3-nacl   # the Python client's runtime (nacl: sealed)
  python3-venv python3-setuptools python3-wheel python3-pip   # its offline install (pip, venv)
  lintian dpkg-dev file                     # the Debian packages: checked, their Depends found
  prometheus                                # promtool: /metrics and the alert rules checked
  mono-mcs mono-runtime libnunit-cil-dev nunit-console   # the C# binding's build and tests
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
