#!/usr/bin/env bash
# The C# binding under Debian's mono: builds the Hapfem assembly from the Unity package's
# Runtime/ (as a Unity project would compile it), its NUnit tests, and the package's samples
# against a UnityEngine stub (compile only); starts hapfemd on the default scene (127.0.0.1,
# free ports) and runs the tests with nunit-console.
# Usage: run_csharp_tests.sh SOURCE_DIR HAPFEMD LIBRARY_DIR WORK_DIR
set -euo pipefail
. "$(dirname "$0")/../daemon.sh"
source=$1 hapfemd=$2 library_dir=$3 work=$4
package=$source/clients/unity/com.hapfem.client
rm -rf "$work" && mkdir -p "$work"
nunit=$(dirname "$(find /usr/lib/cli /usr/lib/mono -name nunit.framework.dll 2>/dev/null | head -1)")
[ -n "$nunit" ] || { echo "run_csharp_tests: no nunit.framework.dll (libnunit-cil-dev)" >&2; exit 1; }

mcs -nologo -warnaserror -target:library -out:"$work/Hapfem.dll" "$package"/Runtime/*.cs
cp "$package/Runtime/Hapfem.dll.config" "$work/"
mcs -nologo -warnaserror -target:library -out:"$work/HapfemTests.dll" -r:"$work/Hapfem.dll" \
  -r:"$nunit/nunit.framework.dll" "$source/tests/csharp/HapfemTests.cs"
mcs -nologo -warnaserror -target:library -out:"$work/HapfemSamples.dll" -r:"$work/Hapfem.dll" \
  "$source/tests/csharp/UnityEngineStub.cs" "$package"/Samples~/*/*.cs
echo "run_csharp_tests: Hapfem.dll, its tests and the samples compiled"

start_daemon "$hapfemd" "$source/configs/default.toml" "$work"

cd "$work"
# The library from the build tree, found by the name the dllmap gives (libhapfem_client.so.1).
HAPFEM_PORT=$daemon_port LD_LIBRARY_PATH=$library_dir timeout 300 \
  nunit-console -nologo -labels "$work/HapfemTests.dll" | tee "$work/nunit.log"
# nunit-console 2.6 says "Tests run: N, Errors: E, Failures: F, ..." and exits non-zero on a
# failure; the plain line below is for readers of CI's output.
summary=$(grep -E '^Tests run:' "$work/nunit.log")
run=$(sed -E 's/^Tests run: ([0-9]+).*/\1/' <<<"$summary")
bad=$(sed -E 's/.*Errors: ([0-9]+), Failures: ([0-9]+).*/\1 + \2/' <<<"$summary")
failed=$((bad))
echo "csharp: $((run - failed)) passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$run" -gt 0 ]
