"""hapfem_client: a small Python client of hapfemd (docs/CLIENTS.md).

    from hapfem_client import Session
    with Session(port=47600) as s:   # a haptic session on 127.0.0.1, connected
        s.send_pose((0.35, 0.0, 0.07))
        s.poll(0.001)
        print(s.contact.force_n if s.contact else "no model yet")

Needs flatbuffers and numpy (Debian's python3-flatbuffers, python3-numpy). The protocol's
generated code is the package hapfem.wire, installed beside this one.
"""
from . import sealing, wire
from .sealing import SealingError, read_key_file
from .session import Session, SessionError, now_ns
from .visual import VisualSurface

__all__ = ["Session", "SessionError", "SealingError", "VisualSurface", "now_ns", "read_key_file",
           "sealing", "wire"]
