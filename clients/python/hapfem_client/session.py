"""One session with hapfemd over UDP (docs/PROTOCOL.md): the handshake, the envelope
bookkeeping, reliable Control delivery (retransmitted until acknowledged), Ping when idle,
the newest contact model, the mesh (with MissingChunks) and vertex frames. Single-threaded:
call poll() often (it handles what arrived and the timers); send_pose() sends at once.
"""
import socket
import time

import numpy as np

from . import sealing, wire
from .visual import VisualSurface

MS = 1_000_000
# The Control messages that are not kept and retransmitted (docs/PROTOCOL.md section 4).
UNRELIABLE_CONTROL = ("Ping", "Pong", "Goodbye", "Challenge", "Reject")


def now_ns():
    return time.monotonic_ns()


def _mesh_parts(welcome):
    """The parts of the object's mesh to ask for (docs/PROTOCOL.md section 6)."""
    parts = [wire.PART_REST_POSITIONS, wire.PART_TRIANGLES]
    if welcome["frame_layout"] == wire.LAYOUT_BOUND_NODES:
        parts += [wire.PART_VISUAL_TRIANGLES, wire.PART_VISUAL_BINDING]
    if welcome["visual_vertex_count"] > 0:
        parts.append(wire.PART_VISUAL_NORMALS)
    if welcome["visual_tex_coords"]:
        parts.append(wire.PART_VISUAL_TEX_COORDS)
    return parts


class SessionError(RuntimeError):
    pass


def _array(vector, dtype):
    """A FlatBuffers vector read as numpy (the generated AsNumpy gives 0 for an absent one)."""
    if isinstance(vector, int):
        return np.zeros(0, dtype=dtype)
    return vector.astype(dtype)


def _newer(a, b):
    """Serial-number order of 32-bit sequences: a is newer than b."""
    d = (a - b) & 0xFFFFFFFF
    return 0 < d < 0x80000000


def _tool_and_world(w):
    """The Welcome's tool, gravity and up (docs/PROTOCOL.md section 3); None each from an
    older server that does not send them."""
    t, g, up = w.Tool(), w.GravityMPerS2(), w.Up()
    return {"tool": None if t is None else {"shape": t.Shape(), "radius_m": t.RadiusM(),
                                           "length_m": t.LengthM()},
            "gravity_m_per_s2": None if g is None else (g.X(), g.Y(), g.Z()),
            "up": None if up is None else (up.X(), up.Y(), up.Z())}


class Session:
    def __init__(self, host="127.0.0.1", port=47600, role=wire.ROLE_HAPTIC,
                 name="hapfem-python", limits=(3.3, 400.0, 2.0), streams=(),
                 fetch_mesh=False, key=None):
        """key: the server's pre-shared key (32 bytes, e.g. sealing.read_key_file(path)): the
        sealed mode, every datagram an AEAD box (docs/PROTOCOL.md section 11; python3-nacl).
        None: the plain protocol."""
        self.role, self.name, self.limits = role, name, limits
        self.streams = list(streams)
        if role == wire.ROLE_HAPTIC:
            self.streams.append((wire.STREAM_CONTACT_MODELS, 1000.0))
        self.fetch_mesh = fetch_mesh
        self.socket = socket.socket(socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)[0][0],
                                    socket.SOCK_DGRAM)
        self.socket.connect((host, port))
        self.session_id = 0
        self.welcome = None
        self.connected = False
        self.closed_reason = None
        self._sequence = [0] * 7
        self._newest = wire.EnvelopeFields()
        self._newest_ns = 0
        self._last_sent_ns = self._last_received_ns = 0
        self._control_next = 3      # Hello is Control 1, Connect 2
        self._control_expected = 3  # the Welcome is the server's Control 2
        self._pending = {}          # reliable Control sequence -> [bytes, due_ns, timeout_ns, sent]
        self._ack_owed = False
        self._rtt_ns = None
        self.contact = None         # the newest wire.Contact
        self._contact_sequence = 0
        self.contact_received_ns = 0
        self.contact_models = 0
        self.stats = None
        self.command_results = {}
        self._next_command = 1
        self.mesh = None            # (rest positions, m: float32 (N, 3); triangles: uint32 (M, 3))
        self.visual = None          # the visual surface (visual.py), with the mesh, if the scene has one
        self._parts = {}
        self._last_request_ns = 0
        self._last_chunk_ns = 0
        self.frame = None           # the newest complete frame: positions, m, float32 (N, 3)
        self.frame_id = None
        self.frame_tick = None      # the server tick it shows (compare contact models of the same)
        self.frames_completed = 0
        self._frame_positions = None
        self._frame_of_vertex = None
        # The sealed mode: the handshake's sealer, this session's key pair, and (after the
        # Welcome) the session's sealer.
        self._key = key
        self._handshake = sealing.HandshakeSealer(key) if key is not None else None
        self._key_pair = sealing.key_pair() if key is not None else None
        self._session_sealer = None

    # ------------------------------------------------------------------ sending
    def _envelope(self, channel, sequence, now):
        return wire.EnvelopeFields(
            self.session_id, channel, sequence, now, self._newest.channel,
            self._newest.sequence, self._newest.send_time_ns,
            now - self._newest_ns if self._newest_ns else 0,
            self._control_expected - 1 if self.connected else 0)

    def _send(self, data, now):
        if self._handshake is not None:
            data = (self._session_sealer or self._handshake).seal(data)
        try:
            self.socket.send(data)
        except OSError:
            return  # e.g. nobody listens (ECONNREFUSED): the timers decide
        self._last_sent_ns = now
        if self.connected:
            self._ack_owed = False

    def _send_reliable(self, kind, now, **values):
        sequence = self._control_next
        self._control_next += 1
        data = wire.encode_simple(self._envelope(wire.CONTROL, sequence, now), kind, **values)
        timeout = max(20 * MS, 2 * (self._rtt_ns or 0))
        self._pending[sequence] = [data, now + timeout, timeout, 1]
        self._send(data, now)
        return sequence

    def _send_unreliable(self, kind, now, **values):
        data = wire.encode_simple(self._envelope(wire.CONTROL, self._control_next - 1, now),
                                  kind, **values)
        self._send(data, now)

    def send_pose(self, position_m, orientation_wxyz=(1.0, 0.0, 0.0, 0.0),
                  velocity_m_per_s=(0.0, 0.0, 0.0), grasp=False):
        """Sends the probe's pose; returns its sequence (the contact models echo it). grasp:
        hold the surface under the tool (a device's grasp button held; docs/HAPTICS.md)."""
        if not self.connected:
            raise SessionError("send_pose: not connected")
        now = now_ns()
        self._sequence[wire.PROBE] += 1
        sequence = self._sequence[wire.PROBE]
        self._send(wire.encode_pose(self._envelope(wire.PROBE, sequence, now), position_m,
                                    orientation_wxyz, velocity_m_per_s, grasp=grasp), now)
        return sequence

    def command(self, kind, argument="", timeout_s=2.0):
        """Sends a Command and waits for its result: (error code, detail)."""
        command_id = self._next_command
        self._next_command += 1
        self._send_reliable("Command", now_ns(), command_id=command_id, kind=kind,
                            argument=argument)
        deadline = time.monotonic() + timeout_s
        while command_id not in self.command_results and time.monotonic() < deadline:
            self.poll(0.005)
        if command_id not in self.command_results:
            raise SessionError("command: no result within the timeout")
        return self.command_results.pop(command_id)

    # ------------------------------------------------------------------ connecting
    def connect(self, timeout_s=6.0, attempts=20, interval_s=0.25):
        """Hello -> Challenge -> Connect -> Welcome. Raises SessionError on Reject or silence."""
        deadline = time.monotonic() + timeout_s
        cookie = None
        for _ in range(attempts):
            now = now_ns()
            if cookie is None:
                data = wire.encode_hello(self._envelope(wire.CONTROL, 1, now), self.role,
                                         self.name, self.limits, self.streams)
            else:
                data = wire.encode_connect(self._envelope(wire.CONTROL, 2, now), cookie,
                                           self.role, self.name, self.limits, self.streams,
                                           self._key_pair[0] if self._key_pair else None)
            self._send(data, now)
            answer_by = min(deadline, time.monotonic() + interval_s)
            while time.monotonic() < answer_by:
                r = self._receive(max(0.0, answer_by - time.monotonic()))
                if r is None:
                    continue
                if r.kind == "Reject":
                    raise SessionError(f"rejected: reason {r.message.Reason()}, "
                                       f"{(r.message.Detail() or b'').decode()}")
                if r.kind == "Challenge" and cookie is None:
                    cookie = bytes(r.message.Cookie(i) for i in range(r.message.CookieLength()))
                    break
                if r.kind == "Welcome":
                    return self._on_welcome(r)
            if time.monotonic() >= deadline:
                break
        raise SessionError("no answer from the server")

    def _on_welcome(self, r):
        w = r.message
        o = w.Object()
        self.session_id = w.SessionId()
        if self._handshake is not None:
            server_public = bytes(w.PublicKey(i) for i in range(w.PublicKeyLength()))
            if len(server_public) != 32:
                raise SessionError("sealed mode: the Welcome carries no server public key")
            send, receive = sealing.client_session_keys(*self._key_pair, server_public,
                                                        self._key)
            self._session_sealer = sealing.SessionSealer(self.session_id, send, receive)
        self.welcome = {"tick_rate_hz": w.TickRateHz(), "object_id": o.ObjectId(),
                        "mesh_version": o.MeshVersion(), "vertex_count": o.VertexCount(),
                        "triangle_count": o.TriangleCount(),
                        "frame_layout": o.FrameLayout(),
                        "visual_vertex_count": o.VisualVertexCount(),
                        "visual_triangle_count": o.VisualTriangleCount(),
                        "visual_tex_coords": bool(o.VisualTexCoords()),
                        "ping_interval_ms": w.PingIntervalMs(),
                        "drop_after_ms": w.DropAfterMs()}
        self.welcome.update(_tool_and_world(w))
        self.connected = True
        self._ack_owed = True
        n = o.VertexCount()
        self._frame_positions = np.zeros((n, 3), dtype=np.float32)
        self._frame_of_vertex = np.full(n, -1, dtype=np.int64)  # -1: no frame yet
        now = now_ns()
        if self.fetch_mesh:
            for part in _mesh_parts(self.welcome):
                self._send_reliable("MeshRequest", now, object_id=o.ObjectId(), part=part)
            self._last_chunk_ns = self._last_request_ns = now
        self.poll(0)
        return self.welcome

    def __enter__(self):
        """`with Session(...) as s:` connects (if not yet) and closes at the end."""
        if not self.connected:
            self.connect()
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        """Goodbye, three times, 10 ms apart."""
        if self.connected:
            for i in range(3):
                self._send_unreliable("Goodbye", now_ns())
                if i < 2:
                    time.sleep(0.01)
        self.connected = False
        self.closed_reason = self.closed_reason or "client goodbye"
        self.socket.close()

    # ------------------------------------------------------------------ receiving
    def _receive(self, timeout_s):
        self.socket.settimeout(timeout_s if timeout_s > 0 else 0.0)
        try:
            data = self.socket.recv(2048)
        except (BlockingIOError, socket.timeout, TimeoutError, ConnectionRefusedError):
            return None
        if self._handshake is not None:
            data = self._unseal(data)
            if data is None:
                return None
        r = wire.decode(data)
        if r is None:
            return None
        now = now_ns()
        e = r.envelope
        if self.connected and e.session_id != self.session_id:
            return None
        # Round trips from datagrams that are never retransmitted (docs/PROTOCOL.md section 4:
        # a reliable Control datagram's echo may be of its first sending).
        reliable = e.channel == wire.CONTROL and r.kind not in UNRELIABLE_CONTROL
        if e.echo_sequence and e.echo_send_time_ns and not reliable:
            self._rtt_ns = max(0, now - e.echo_send_time_ns - e.echo_hold_ns)
        self._newest, self._newest_ns, self._last_received_ns = e, now, now
        return r

    def _unseal(self, data):
        """The plain datagram inside a sealed one, or None (not sealed, forged, replayed)."""
        header = sealing.read_header(data)
        if header is None:
            return None
        if header[0] == sealing.HANDSHAKE:
            return self._handshake.open(data)
        return self._session_sealer.open(data) if self._session_sealer else None

    def poll(self, timeout_s=0.0):
        """Handles every datagram that arrives within timeout_s (at least the waiting ones) and
        the timers. Returns the number handled."""
        handled = 0
        deadline = time.monotonic() + timeout_s
        while True:
            r = self._receive(max(0.0, deadline - time.monotonic()) if handled == 0 else 0.0)
            if r is None:
                break
            handled += 1
            if self.connected:
                self._handle(r, now_ns())
        self._timers(now_ns())
        return handled

    def _handle(self, r, now):
        e = r.envelope
        for sequence in [s for s in self._pending if not _newer(s, e.control_ack)]:
            del self._pending[sequence]
        if e.channel == wire.CONTROL:
            if r.kind == "Ping":
                self._send_unreliable("Pong", now, ping_sequence=e.sequence)
            elif r.kind == "Goodbye":
                self.connected = False
                self.closed_reason = f"server goodbye (reason {r.message.Reason()})"
            elif r.kind not in UNRELIABLE_CONTROL:
                if e.sequence != self._control_expected:
                    self._ack_owed = not _newer(e.sequence, self._control_expected)
                    return
                self._control_expected += 1
                self._ack_owed = True
                if r.kind == "CommandResult":
                    m = r.message
                    self.command_results[m.CommandId()] = (m.Error(),
                                                           (m.Detail() or b"").decode())
            return
        if r.kind == "ContactModel":
            if self.contact is None or _newer(e.sequence, self._contact_sequence):
                self._contact_sequence = e.sequence
                self.contact = wire.contact_of(r.message)
                self.contact_received_ns = now
                self.contact_models += 1
        elif r.kind == "Stats":
            s = r.message
            self.stats = {"sim_tick": s.SimTick(), "step_ms_median": s.StepMsMedian(),
                          "step_ms_p99": s.StepMsP99(), "ticks_missed": s.TicksMissed(),
                          "sessions": s.Sessions(), "rotation_spread_rad": s.RotationSpreadRad()}
        elif r.kind == "MeshChunk":
            self._on_mesh_chunk(r.message, now)
        elif r.kind == "VertexFrameChunk":
            self._on_frame_chunk(r.message)

    def _on_mesh_chunk(self, c, now):
        if self.mesh is not None or c.ObjectId() != self.welcome["object_id"]:
            return
        part = self._parts.setdefault(c.Part(), {"version": c.MeshVersion(), "chunks": {},
                                                 "count": c.ChunkCount()})
        if c.MeshVersion() != part["version"]:
            return
        self._last_chunk_ns = now
        # Each array as docs/PROTOCOL.md section 6 says the part carries it.
        part["chunks"][c.ChunkIndex()] = (_array(c.PositionsMAsNumpy(), np.float32),
                                          _array(c.IndicesAsNumpy(), np.uint32),
                                          _array(c.ValuesAsNumpy(), np.float32))
        wanted = _mesh_parts(self.welcome)
        if any(p not in self._parts or len(self._parts[p]["chunks"]) != self._parts[p]["count"]
               for p in wanted):
            return

        def whole(part_id, array):
            p = self._parts.get(part_id)
            if p is None:
                return None
            return np.concatenate([p["chunks"][i][array] for i in range(p["count"])])

        rest = whole(wire.PART_REST_POSITIONS, 0).reshape(-1, 3)
        triangles = whole(wire.PART_TRIANGLES, 1).reshape(-1, 3)
        if self.welcome["visual_vertex_count"] > 0:
            self.visual = VisualSurface(
                self.welcome["frame_layout"], rest, triangles,
                whole(wire.PART_VISUAL_TRIANGLES, 1), whole(wire.PART_VISUAL_BINDING, 1),
                whole(wire.PART_VISUAL_BINDING, 2), whole(wire.PART_VISUAL_NORMALS, 2),
                whole(wire.PART_VISUAL_TEX_COORDS, 2))
        self.mesh = (rest, triangles)

    def _on_frame_chunk(self, c):
        if c.MeshVersion() != self.welcome["mesh_version"] or self._frame_positions is None:
            return
        frame, first, count = c.FrameId(), c.FirstVertex(), c.Count()
        if first + count > len(self._frame_of_vertex):
            return
        if c.Encoding() == wire.ENCODING_FLOAT32:
            values = _array(c.PositionsMAsNumpy(), np.float32)
        else:
            b = c.Bounds()
            lo, hi = b.MinM(wire.Vec3.Vec3()), b.MaxM(wire.Vec3.Vec3())
            lo = np.array((lo.X(), lo.Y(), lo.Z()), dtype=np.float64)
            hi = np.array((hi.X(), hi.Y(), hi.Z()), dtype=np.float64)
            q = _array(c.QuantizedAsNumpy(), np.float64)
            if q.size < 3 * count:
                return
            values = (lo + q[:3 * count].reshape(-1, 3) / 65535.0 * (hi - lo)).ravel()
        if values.size < 3 * count:
            return
        values = values[:3 * count].reshape(-1, 3).astype(np.float32)
        # Each vertex takes the chunk's frame if it is newer than the one it holds (serial order
        # of 32-bit ids, as _newer).
        held = self._frame_of_vertex[first:first + count]
        ahead = (frame - held) & 0xFFFFFFFF
        take = (held < 0) | ((ahead > 0) & (ahead < 0x80000000))
        self._frame_of_vertex[first:first + count][take] = frame
        self._frame_positions[first:first + count][take] = values[take]
        if frame != self.frame_id and np.all(self._frame_of_vertex == frame):
            self.frame_id = frame
            self.frame_tick = c.SimTick()
            self.frame = self._frame_positions.copy()
            self.frames_completed += 1

    def _timers(self, now):
        if not self.connected:
            return
        if now - self._last_received_ns > self.welcome["drop_after_ms"] * MS:
            self.connected = False
            self.closed_reason = "timeout"
            return
        for entry in self._pending.values():
            if now >= entry[1]:
                if entry[3] >= 11:
                    self.connected = False
                    self.closed_reason = "control lost"
                    return
                self._send(entry[0], now)
                entry[2] = min(2 * entry[2], 1000 * MS)
                entry[1] = now + entry[2]
                entry[3] += 1
        if self.fetch_mesh and self.mesh is None and now - self._last_chunk_ns > max(
                20 * MS, 2 * (self._rtt_ns or 0)):
            for part_id, part in self._parts.items():
                missing = [i for i in range(part["count"]) if i not in part["chunks"]]
                if missing:
                    self._send_reliable("MissingChunks", now, object_id=self.welcome["object_id"],
                                        mesh_version=part["version"], part=part_id,
                                        chunk_indices=missing)
            # A part of which nothing came 1 s after it was asked for is asked for again
            # (docs/PROTOCOL.md section 6): a transfer whose every chunk was lost.
            if now - self._last_request_ns > 1000 * MS:
                for part_id in _mesh_parts(self.welcome):
                    if part_id not in self._parts:
                        self._send_reliable("MeshRequest", now,
                                            object_id=self.welcome["object_id"], part=part_id)
                self._last_request_ns = now
            self._last_chunk_ns = now
        if self._ack_owed:
            self._send_unreliable("Pong", now, ping_sequence=0)
        elif now - self._last_sent_ns > self.welcome["ping_interval_ms"] * MS:
            self._send_unreliable("Ping", now)
