#!/usr/bin/env bash
# The Debian packages (cmake/packaging.cmake): cpack builds them from the build tree; each must
# pass lintian with no error, hold what it is for, and declare what it needs: every library
# the C API's shared library loads comes from a package its Depends names. Prints each
# package's control fields and contents.
# Usage: debian_packages.sh BUILD_DIR WORK_DIR ABI_VERSION (the SONAME's number)
set -euo pipefail
build=$1 work=$2 abi=$3
runtime=libhapfem-client$abi
rm -rf "$work" && mkdir -p "$work"
step() { printf 'debian_packages: %s\n' "$*"; }
fail() { printf 'debian_packages: FAILED: %s\n' "$*" >&2; exit 1; }

step "cpack -G DEB"
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" >cpack.log 2>&1) ||
  { cat "$work/cpack.log"; fail "cpack"; }

deb() { ls "$work"/"$1"_*.deb 2>/dev/null | head -1; }
has() {  # has PACKAGE PATH...: the package holds each path
  local package=$1 listing
  shift
  listing=$(dpkg-deb -c "$(deb "$package")" | awk '{print $6}' | sed 's|^\.||')
  for path in "$@"; do
    grep -qxE "$path" <<<"$listing" || fail "$package holds no $path"
  done
}

for package in hapfem "$runtime" libhapfem-client-dev python3-hapfem; do
  file=$(deb "$package")
  [ -n "$file" ] || fail "no $package package was built"
  step "$(basename "$file"): $(dpkg-deb -f "$file" Depends)"
  dpkg-deb -c "$file" | awk '{print "  " $6}' | grep -v '/$'
  lintian --tag-display-limit 0 "$file" >"$work/lintian-$package.txt" 2>&1 || true
  sed 's/^/  lintian: /' "$work/lintian-$package.txt"
  if grep -q '^E: ' "$work/lintian-$package.txt"; then fail "lintian reports errors on $package"; fi
done

has hapfem /usr/bin/hapfemd /usr/bin/hapfem-load /usr/bin/hapfem-device /usr/bin/hapfem-view \
  '/usr/lib/[^/]+/hapfem/devices/libhapfem-device-sim-touch.so' \
  '/usr/lib/[^/]+/hapfem/devices/libhapfem-device-dhd.so' \
  /etc/hapfem/hapfemd.toml /lib/systemd/system/hapfemd.service \
  '/lib/systemd/system/hapfemd@.service' /usr/share/hapfem/scenes/beam.toml \
  /usr/share/doc/hapfem/copyright /usr/share/doc/hapfem/OPERATIONS.md \
  /usr/share/hapfem/monitoring/hapfem-dashboard.json /usr/share/hapfem/monitoring/hapfem-alerts.yml \
  /usr/share/hapfem/devices/touch.toml /usr/share/hapfem/devices/omega.toml
has "$runtime" "/usr/lib/[^/]+/libhapfem_client.so.$abi\..*" "/usr/share/doc/$runtime/copyright"
has libhapfem-client-dev /usr/include/hapfem/hapfem_client.h /usr/include/hapfem/clients/client.h \
  /usr/include/hapfem/protocol/hapfem_generated.h '/usr/lib/[^/]+/cmake/hapfem/hapfemConfig.cmake' \
  '/usr/lib/[^/]+/pkgconfig/hapfem_client.pc' '/usr/lib/[^/]+/libhapfem_client.so' \
  '/usr/lib/[^/]+/hapfem/unity/com.hapfem.client/package.json' \
  '/usr/lib/[^/]+/hapfem/unity/com.hapfem.client/Runtime/Session.cs' \
  '/usr/lib/[^/]+/hapfem/unity/com.hapfem.client/Runtime/Plugins/x86_64/libhapfem_client.so'
has python3-hapfem /usr/lib/python3/dist-packages/hapfem_client/session.py \
  /usr/lib/python3/dist-packages/hapfem/wire/Datagram.py /usr/share/doc/python3-hapfem/copyright
[ "$(dpkg-deb -f "$(deb hapfem)" Conffiles 2>/dev/null; dpkg-deb -I "$(deb hapfem)" conffiles)" != "" ] ||
  fail "hapfem marks no conffile"

# Every library the runtime package's shared object needs comes from a package it depends on.
mkdir -p "$work/runtime"
dpkg-deb -x "$(deb "$runtime")" "$work/runtime"
library=$(find "$work/runtime" -name "libhapfem_client.so.$abi.*" -type f)
depends=$(dpkg-deb -f "$(deb "$runtime")" Depends)
depended=$(sed -e 's/ ([^)]*)//g' -e 's/, /\n/g' <<<"$depends")  # the names, one a line
for needed in $(objdump -p "$library" | awk '$1 == "NEEDED" {print $2}'); do
  # The file the loader takes for it, and the package that installed that file.
  path=$(ldd "$library" | awk -v n="$needed" '$1 == n {print $3} $1 ~ ("/" n "$") {print $1}')
  [ -n "$path" ] || fail "the loader finds no $needed (NEEDED by libhapfem_client)"
  owner=$( (dpkg -S "$path" 2>/dev/null || dpkg -S "$(realpath "$path")" 2>/dev/null) |
    head -1 | cut -d: -f1)
  [ -n "$owner" ] || fail "$needed (NEEDED by libhapfem_client) belongs to no installed package"
  grep -qxF "$owner" <<<"$depended" || fail "$needed is $owner's, not in Depends: $depends"
  step "libhapfem_client needs $needed: from $owner, which Depends names"
done
# The Python package imports on Debian's python3 from where it installs.
mkdir -p "$work/python"
dpkg-deb -x "$(deb python3-hapfem)" "$work/python"
/usr/bin/python3 -c "import sys; sys.path.insert(0, sys.argv[1]); import hapfem_client, hapfem.wire
print('debian_packages: python3-hapfem imports', hapfem_client.__name__, hapfem.wire.__name__)" \
  "$work/python/usr/lib/python3/dist-packages"
step "all packages built, lintian-clean, complete"
