#!/usr/bin/env bash
# Makes the organ scene's files in configs/organ/: the surfaces (scripts/make-organ.py) and the
# tetrahedral mesh hapfem-mesh fills them with (the tumour as physical group 2).
# Usage: scripts/make-organ.sh [path to hapfem-mesh, default build/release/mesher/hapfem-mesh]
set -euo pipefail
cd "$(dirname "$0")/.."
mesher="${1:-build/release/mesher/hapfem-mesh}"
/usr/bin/python3 scripts/make-organ.py configs/organ
"$mesher" configs/organ/organ.obj --region configs/organ/tumour.obj \
  -o configs/organ/organ.msh --tets 4000
