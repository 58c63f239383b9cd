#!/usr/bin/python3
"""hapfem Python client example: a haptic session lowers a probe onto the body until it feels
0.5 N, and a viewer session downloads the surface mesh and one vertex frame.

    PYTHONPATH=clients/python /usr/bin/python3 clients/python/example.py [--port 47600]
    (or, with the package installed: python3 example.py [--host 127.0.0.1] [--port 47600]
     [--key-file hapfemd.key], the last for a daemon in the sealed mode)

Exit status 0 when both worked (a force of at least 0.3 N felt; the mesh and a frame of the
surface's size received), 1 otherwise.
"""
import argparse
import math
import sys
import time

from hapfem_client import SealingError, Session, SessionError, read_key_file, wire


def feel(host, port, key):
    s = Session(host, port, name="hapfem-python-example", key=key)
    w = s.connect()
    print(f"haptic: connected, {w['tick_rate_hz']:.0f} Hz, {w['vertex_count']} surface vertices")
    z, felt = 0.11, 0.0
    next_t = time.monotonic()
    for _ in range(4000):
        z -= 0.02e-3  # 2 cm/s from 6 cm over the top face at rest (z = 0.05 m), 2 cm probe
        s.send_pose((0.2, 0.0, z), velocity_m_per_s=(0.0, 0.0, -0.02))
        next_t += 0.001
        s.poll(max(0.0, next_t - time.monotonic()))
        if s.contact is not None:
            felt = max(felt, math.sqrt(sum(f * f for f in s.contact.force_n)))
        if felt >= 0.5:
            break
    force = s.contact.force_n if s.contact else (0.0, 0.0, 0.0)
    print(f"haptic: probe at z = {z:.4f} m, force ({force[0]:.3f}, {force[1]:.3f}, "
          f"{force[2]:.3f}) N, largest {felt:.3f} N, {s.contact_models} contact models")
    s.close()
    return felt >= 0.3


def view(host, port, key):
    with Session(host, port, role=wire.ROLE_VIEWER, name="hapfem-python-viewer",
                 streams=[(wire.STREAM_VERTEX_FRAMES, 30.0)], fetch_mesh=True, key=key) as s:
        deadline = time.monotonic() + 5.0
        while (s.mesh is None or s.frame is None) and time.monotonic() < deadline:
            s.poll(0.01)
    if s.mesh is None or s.frame is None:
        print("viewer: no mesh or frame within 5 s")
        return False
    rest, triangles = s.mesh  # numpy: float32 (N, 3) and uint32 (M, 3)
    sag = float(abs(s.frame - rest).max())
    print(f"viewer: mesh of {rest.shape[0]} vertices and {triangles.shape[0]} triangles, "
          f"frame {s.frame_id} of {s.frame.shape[0]} vertices, {sag * 1e3:.1f} mm from rest")
    return rest.shape == (s.welcome["vertex_count"], 3) and s.frame.shape == rest.shape


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=47600)
    parser.add_argument("--key-file", help="the server's pre-shared key: the sealed mode")
    a = parser.parse_args()
    try:
        key = read_key_file(a.key_file) if a.key_file else None
        ok = feel(a.host, a.port, key) and view(a.host, a.port, key)
    except (SessionError, SealingError) as e:
        print(f"example.py: {e}", file=sys.stderr)
        return 1
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
