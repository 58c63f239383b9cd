"""hapfem_client: a small Python client of hapfemd (docs/CLIENTS.md).

    from hapfem_client import Session
    s = Session(port=47600)          # a haptic session on 127.0.0.1
    s.connect()
    s.send_pose((0.35, 0.0, 0.07))
    s.poll(0.001)
    print(s.contact.force_n if s.contact else "no model yet")
    s.close()

Needs Debian's python3-flatbuffers and the flatc output of protocol/hapfem.fbs on the path
(build/release/protocol/python, or the folder named by HAPFEM_PYTHON_GENERATED).
"""
from . import wire
from .session import Session, SessionError, now_ns

__all__ = ["Session", "SessionError", "now_ns", "wire"]
