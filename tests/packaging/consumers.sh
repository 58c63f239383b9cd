#!/usr/bin/env bash
# What a user gets from `cmake --install`: the build tree installed into a scratch root
# (DESTDIR), the installed hapfemd started on its installed config (on free ports, 127.0.0.1),
# and outside programs built against the installed tree that must each feel a force:
#   - a CMake project with find_package(hapfem): a C++ program (hapfem::client) and the C
#     example (hapfem::c_api);
#   - the C example built with `cc ... $(pkg-config --cflags --libs hapfem_client)`;
#   - the documented use in <hapfem/hapfem_client.h>, compiled as C;
# and the installed hapfem-load draws its plot with the script installed beside it.
# Usage: consumers.sh BUILD_DIR WORK_DIR SOURCE_DIR
set -euo pipefail
. "$(dirname "$0")/../daemon.sh"
build=$1 work=$2 source=$3
rm -rf "$work" && mkdir -p "$work"
root=$work/root
step() { printf 'consumers: %s\n' "$*"; }
cache() { sed -n "s|^$1:[A-Z]*=||p" "$build/CMakeCache.txt"; }

# --prefix P puts everything under P, the config and the units too (at /usr they go to /etc
# and /lib/systemd/system, as for the packages).
step "cmake --install $build --prefix $work/prefix"
cmake --install "$build" --prefix "$work/prefix" >"$work/install-prefix.log"
for file in etc/hapfem/hapfemd.toml lib/systemd/system/hapfemd.service bin/hapfemd; do
  [ -f "$work/prefix/$file" ] || { echo "consumers: --prefix installed no $file" >&2; exit 1; }
done

step "DESTDIR=$root cmake --install $build"
DESTDIR=$root cmake --install "$build" >"$work/install.log"
prefix=$root$(cache CMAKE_INSTALL_PREFIX)
libdir=$prefix/$(cache CMAKE_INSTALL_LIBDIR)
config=$(find "$root" -path '*/hapfem/hapfemd.toml' | head -1)
[ -n "$config" ] || { echo "consumers: no hapfem/hapfemd.toml installed" >&2; exit 1; }

# The installed daemon on its installed config, on free ports.
start_daemon "$prefix/bin/hapfemd" "$config" "$work"
step "installed hapfemd on udp 127.0.0.1:$daemon_port"

run() {  # a client, bounded in time, with the installed library on the loader's path
  step "run $*"
  LD_LIBRARY_PATH=$libdir timeout 60 "$@"
}

# 1. A CMake project with find_package(hapfem).
step "configure and build tests/packaging/consumer against $prefix"
cmake -S "$source/tests/packaging/consumer" -B "$work/consumer" -G Ninja \
  -DCMAKE_PREFIX_PATH="$prefix" -DHAPFEM_C_EXAMPLE="$source/clients/c_api/example.c" \
  >"$work/consumer-configure.log"
cmake --build "$work/consumer" >"$work/consumer-build.log"
run "$work/consumer/press_cxx" "$daemon_port"
run "$work/consumer/press_c" 127.0.0.1 "$daemon_port"

# 2. A C program with pkg-config.
export PKG_CONFIG_PATH=$libdir/pkgconfig
step "cc example.c \$(pkg-config --cflags --libs hapfem_client): $(pkg-config --cflags --libs hapfem_client)"
# shellcheck disable=SC2046
cc -std=c11 -Wall -Wextra -Werror -o "$work/press_pkgconfig" "$source/clients/c_api/example.c" \
  $(pkg-config --cflags --libs hapfem_client) -lm
run "$work/press_pkgconfig" 127.0.0.1 "$daemon_port"

# 3. The header's documented uses (from "Minimal use:" to "tests/packaging compiles"), as C.
header=$(pkg-config --variable=includedir hapfem_client)/hapfem/hapfem_client.h
{
  echo '#include <stdio.h>'
  echo '#include <hapfem/hapfem_client.h>'
  echo 'int main(void) {'
  # Its code lines are indented by three spaces after the comment's " *"; prose is not.
  sed -n '/Minimal use:/,/tests\/packaging compiles/p' "$header" | grep -E '^ \*(   |$)' |
    sed -e 's/^ \*//'
  echo 'return 0; }'
} >"$work/header_example.c"
step "compile the header's documented use"
cc -std=c11 -Wall -Wextra -Werror -o "$work/header_example" "$work/header_example.c" \
  $(pkg-config --cflags --libs hapfem_client)
# 4. An installed tool finds its own data: hapfem-load's plot script, relative to itself.
if grep -qF "$source/" "$prefix/bin/hapfem-load"; then
  echo "consumers: the installed hapfem-load names a path of the source tree" >&2
  exit 1
fi
run "$prefix/bin/hapfem-load" --port "$daemon_port" --http-port 0 --duration 1 --plot "$work/load.png"
[ -s "$work/load.png" ] || { echo "consumers: the installed hapfem-load drew no plot" >&2; exit 1; }
# 5. The installed hapfem-device finds its plugins relative to itself.
run "$prefix/bin/hapfem-device" --port "$daemon_port" --device sim-touch --duration 1 --no-reconnect
step "all consumers felt a force; the installed hapfem-load drew its plot, hapfem-device ran"
