"""The installed Python package (python_package.sh): imported from the venv, not the source
tree; the mesh and frames as numpy arrays; the context manager. Usage: PORT VENV_DIR"""
import os
import sys
import time

import numpy as np

import hapfem.wire
import hapfem_client
from hapfem_client import Session, wire

port, venv = int(sys.argv[1]), os.path.realpath(sys.argv[2])
for module in (hapfem_client, hapfem.wire):
    where = os.path.realpath(module.__file__)
    assert where.startswith(venv), f"{module.__name__} imported from {where}, not the venv"

with Session(port=port, role=wire.ROLE_VIEWER, name="python-package-test",
             streams=[(wire.STREAM_VERTEX_FRAMES, 30.0)], fetch_mesh=True) as s:
    assert s.connected
    deadline = time.monotonic() + 5.0
    while (s.mesh is None or s.frame is None) and time.monotonic() < deadline:
        s.poll(0.01)
    assert s.mesh is not None and s.frame is not None, "no mesh or frame in 5 s"
    rest, triangles = s.mesh
    n = s.welcome["vertex_count"]
    assert rest.dtype == np.float32 and rest.shape == (n, 3), (rest.dtype, rest.shape)
    assert triangles.dtype == np.uint32 and triangles.shape == (s.welcome["triangle_count"], 3)
    assert triangles.max() < n
    assert s.frame.dtype == np.float32 and s.frame.shape == (n, 3)
    assert s.frame_tick is not None and s.frame_tick > 0, s.frame_tick
    # configs/default.toml's tool (a 2 cm sphere) and world (gravity -9.81 m/s^2 along z).
    tool = s.welcome["tool"]
    assert tool["shape"] == wire.TOOL_SPHERE and abs(tool["radius_m"] - 0.02) < 1e-7, tool
    assert s.welcome["gravity_m_per_s2"] == (0.0, 0.0, np.float32(-9.81)), s.welcome
    assert s.welcome["up"] == (0.0, 0.0, 1.0), s.welcome["up"]
    # The default beam hangs under gravity: its static tip sag (Euler-Bernoulli) is 7.5 cm, and
    # released from rest it swings to at most twice that.
    moved = float(np.abs(s.frame - rest).max())
    assert 1e-3 < moved < 0.16, moved
assert not s.connected, "the with block closes the session"
print(f"python_package_test: {n} vertices, frame {s.frame_id}, {moved * 1e3:.1f} mm from rest: ok")
