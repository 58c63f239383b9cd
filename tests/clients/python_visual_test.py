"""The Python client's visual surface (hapfem_client.visual) against hapfemd on the organ
(python_visual.sh): the parts arrive, the binding puts the surface where its file does at rest,
and a frame of the sagging body moves it and keeps its normals unit. Usage: PORT VISUAL_OBJ"""
import sys
import time

import numpy as np

from hapfem_client import Session, wire

port, obj = int(sys.argv[1]), sys.argv[2]
with Session(port=port, role=wire.ROLE_VIEWER, name="python-visual-test",
             streams=[(wire.STREAM_VERTEX_FRAMES, 30.0)], fetch_mesh=True) as s:
    assert s.welcome["frame_layout"] == wire.LAYOUT_BOUND_NODES, s.welcome
    deadline = time.monotonic() + 10.0
    while (s.visual is None or s.frame is None or s.frame_tick < 1000) and \
            time.monotonic() < deadline:
        s.poll(0.01)
    assert s.visual is not None and s.frame is not None, "no visual surface or frame in 10 s"
    visual = s.visual
    assert visual.vertex_count == s.welcome["visual_vertex_count"] == 2562
    assert visual.triangles.shape == (5120, 3) and visual.tex_coords.shape == (2562, 2)
    # At rest, every vertex is one of the file's (the reader splits none: one normal and one
    # texture coordinate per position), to float precision.
    file_vertices = np.array([[float(x) for x in line.split()[1:4]]
                              for line in open(obj) if line.startswith("v ")])
    nearest = np.sqrt(((visual.rest_positions[:, None, :] - file_vertices[None]) ** 2)
                      .sum(-1)).min(axis=1)
    assert nearest.max() < 1e-6, nearest.max()
    positions, normals = visual.deform(s.frame)
    moved = np.linalg.norm(positions - visual.rest_positions, axis=1)
    fem_moved = np.linalg.norm(s.frame - s.mesh[0], axis=1)
    # The body sags under gravity by a few mm; the visual surface as much, never more than the
    # FEM's largest displacement by more than a tenth (the binding interpolates it).
    assert 1e-3 < moved.max() < 1.1 * fem_moved.max(), (moved.max(), fem_moved.max())
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-5)
print(f"python_visual_test: {visual.vertex_count} visual vertices from frames of "
      f"{len(s.frame)}, {moved.max() * 1e3:.2f} mm at most from rest (FEM "
      f"{fem_moved.max() * 1e3:.2f} mm): ok")
