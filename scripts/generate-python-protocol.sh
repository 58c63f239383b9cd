#!/usr/bin/env bash
# Writes flatc's Python code for protocol/hapfem.fbs into the Python package
# (clients/python/hapfem/wire). Run after changing the schema; ctest's
# python_protocol_code_is_current fails while the package's copy differs from flatc's output.
set -euo pipefail
cd "$(dirname "$0")/.."
rm -rf clients/python/hapfem
flatc --python -o clients/python protocol/hapfem.fbs
echo "generate-python-protocol: clients/python/hapfem/wire: $(ls clients/python/hapfem/wire | wc -l) files"
