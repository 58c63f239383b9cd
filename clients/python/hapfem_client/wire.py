"""Datagrams of the hapfem protocol (docs/PROTOCOL.md) to and from bytes, with the Python code
flatc generates from protocol/hapfem.fbs (the package hapfem.wire, shipped beside this one and
kept current by scripts/generate-python-protocol.sh) on Debian's python3-flatbuffers.
"""
from dataclasses import dataclass, field

import time

import flatbuffers
from hapfem.wire import (Challenge, Command, CommandResult, Connect, ContactModel,
                         Datagram, DeviceLimits, Envelope, Goodbye, Hello, MeshChunk,
                         MeshRequest, MissingChunks, Ping, Pong, ProbePose, ProxyState,
                         Reject, Stats, StreamRate, Vec3, VertexFrameChunk, Welcome)
from hapfem.wire.Message import Message
from hapfem.wire import Pose as PoseStruct

PROTOCOL_VERSION = 1
MAX_DATAGRAM_BYTES = 1200
HELLO_MIN_BYTES = 256

# Enumerations, as the schema numbers them.
CONTROL, PROBE, CONTACT, PROXY, MESH, FRAMES, STATS = range(7)
ROLE_HAPTIC, ROLE_VIEWER, ROLE_OBSERVER, ROLE_LOAD_TEST = range(4)
STREAM_CONTACT_MODELS, STREAM_PROXY_STATES, STREAM_VERTEX_FRAMES, STREAM_STATS = range(4)
(PART_REST_POSITIONS, PART_TRIANGLES, PART_VISUAL_TRIANGLES, PART_VISUAL_BINDING,
 PART_VISUAL_NORMALS, PART_VISUAL_TEX_COORDS) = range(6)
LAYOUT_SURFACE, LAYOUT_BOUND_NODES, LAYOUT_VISUAL_VERTICES = range(3)
ENCODING_FLOAT32, ENCODING_QUANTIZED16 = range(2)
COMMAND_RESET, COMMAND_PAUSE, COMMAND_RESUME = range(3)
TOOL_SPHERE, TOOL_CAPSULE = range(2)


@dataclass
class EnvelopeFields:
    session_id: int = 0
    channel: int = CONTROL
    sequence: int = 0
    send_time_ns: int = 0
    echo_channel: int = CONTROL
    echo_sequence: int = 0
    echo_send_time_ns: int = 0
    echo_hold_ns: int = 0
    control_ack: int = 0


@dataclass
class Contact:
    """The newest contact model (docs/PROTOCOL.md "The haptic contract")."""
    pose_sequence: int
    position_m: tuple
    force_n: tuple
    torque_n_m: tuple
    stiffness_n_per_m: tuple  # 9 floats, row-major
    validity_radius_m: float
    valid_for_ns: int
    flags: int
    sim_tick: int
    contacts: int


@dataclass
class Received:
    envelope: EnvelopeFields
    kind: str                 # the message's name: "Welcome", "ContactModel", ...
    message: object = None    # the generated reader object
    fields: dict = field(default_factory=dict)


def _finish(builder, envelope, message_type, message):
    Envelope.Start(builder)
    Envelope.AddVersion(builder, PROTOCOL_VERSION)
    Envelope.AddSessionId(builder, envelope.session_id)
    Envelope.AddChannel(builder, envelope.channel)
    Envelope.AddSequence(builder, envelope.sequence)
    Envelope.AddSendTimeNs(builder, envelope.send_time_ns)
    Envelope.AddEchoChannel(builder, envelope.echo_channel)
    Envelope.AddEchoSequence(builder, envelope.echo_sequence)
    Envelope.AddEchoSendTimeNs(builder, envelope.echo_send_time_ns)
    Envelope.AddEchoHoldNs(builder, envelope.echo_hold_ns)
    Envelope.AddControlAck(builder, envelope.control_ack)
    e = Envelope.End(builder)
    Datagram.Start(builder)
    Datagram.AddEnvelope(builder, e)
    Datagram.AddMessageType(builder, message_type)
    Datagram.AddMessage(builder, message)
    builder.FinishSizePrefixed(Datagram.End(builder), b"HAPF")
    return bytes(builder.Output())


def _hello_table(builder, role, name, limits, streams, padding, sent_unix_ms=0):
    name_offset = builder.CreateString(name[:64])
    Hello.StartStreamsVector(builder, len(streams))
    for stream, rate in reversed(streams):
        StreamRate.CreateStreamRate(builder, stream, rate)
    streams_offset = builder.EndVector()
    padding_offset = builder.CreateByteVector(bytes(padding)) if padding else None
    Hello.Start(builder)
    Hello.AddRole(builder, role)
    Hello.AddClientName(builder, name_offset)
    Hello.AddDeviceLimits(builder, DeviceLimits.CreateDeviceLimits(builder, *limits))
    Hello.AddStreams(builder, streams_offset)
    if padding_offset is not None:
        Hello.AddPadding(builder, padding_offset)
    if sent_unix_ms:
        Hello.AddSentUnixMs(builder, sent_unix_ms)
    return Hello.End(builder)


def encode_hello(envelope, role, name, limits, streams):
    """A Hello padded to at least 256 bytes (the server never answers more than it got),
    with the wall clock the sealed mode checks (docs/PROTOCOL.md section 11)."""
    padding = 0
    sent_unix_ms = int(time.time() * 1000)
    while True:
        builder = flatbuffers.Builder(512)
        data = _finish(builder, envelope, Message.Hello,
                       _hello_table(builder, role, name, limits, streams, padding, sent_unix_ms))
        if len(data) >= HELLO_MIN_BYTES:
            return data
        padding += max(1, HELLO_MIN_BYTES - len(data))


def encode_connect(envelope, cookie, role, name, limits, streams, public_key=None):
    """public_key: the client's X25519 key for the sealed mode's session keys (32 bytes)."""
    builder = flatbuffers.Builder(512)
    hello = _hello_table(builder, role, name, limits, streams, 0)
    cookie_offset = builder.CreateByteVector(bytes(cookie))
    key_offset = builder.CreateByteVector(bytes(public_key)) if public_key else None
    Connect.Start(builder)
    Connect.AddCookie(builder, cookie_offset)
    Connect.AddHello(builder, hello)
    if key_offset is not None:
        Connect.AddPublicKey(builder, key_offset)
    return _finish(builder, envelope, Message.Connect, Connect.End(builder))


def encode_pose(envelope, position_m, orientation_wxyz=(1.0, 0.0, 0.0, 0.0),
                velocity_m_per_s=(0.0, 0.0, 0.0), probe_id=0, grasp=False):
    builder = flatbuffers.Builder(256)
    ProbePose.Start(builder)
    ProbePose.AddProbeId(builder, probe_id)
    ProbePose.AddPose(builder, PoseStruct.CreatePose(builder, *position_m, *orientation_wxyz))
    ProbePose.AddLinearVelocityMPerS(builder, Vec3.CreateVec3(builder, *velocity_m_per_s))
    ProbePose.AddAngularVelocityRadPerS(builder, Vec3.CreateVec3(builder, 0.0, 0.0, 0.0))
    if grasp:
        ProbePose.AddGrasp(builder, True)
    return _finish(builder, envelope, Message.ProbePose, ProbePose.End(builder))


def encode_simple(envelope, kind, **values):
    """Ping, Pong(ping_sequence), Goodbye(reason), MeshRequest(object_id, part),
    MissingChunks(object_id, mesh_version, part, chunk_indices), Command(command_id, kind,
    argument)."""
    builder = flatbuffers.Builder(512)
    if kind == "Ping":
        Ping.Start(builder)
        return _finish(builder, envelope, Message.Ping, Ping.End(builder))
    if kind == "Pong":
        Pong.Start(builder)
        Pong.AddPingSequence(builder, values.get("ping_sequence", 0))
        return _finish(builder, envelope, Message.Pong, Pong.End(builder))
    if kind == "Goodbye":
        Goodbye.Start(builder)
        Goodbye.AddReason(builder, values.get("reason", 0))
        return _finish(builder, envelope, Message.Goodbye, Goodbye.End(builder))
    if kind == "MeshRequest":
        MeshRequest.Start(builder)
        MeshRequest.AddObjectId(builder, values["object_id"])
        MeshRequest.AddPart(builder, values["part"])
        return _finish(builder, envelope, Message.MeshRequest, MeshRequest.End(builder))
    if kind == "MissingChunks":
        indices = values["chunk_indices"][:256]
        MissingChunks.StartChunkIndicesVector(builder, len(indices))
        for i in reversed(indices):
            builder.PrependUint16(i)
        vector = builder.EndVector()
        MissingChunks.Start(builder)
        MissingChunks.AddObjectId(builder, values["object_id"])
        MissingChunks.AddMeshVersion(builder, values["mesh_version"])
        MissingChunks.AddPart(builder, values["part"])
        MissingChunks.AddChunkIndices(builder, vector)
        return _finish(builder, envelope, Message.MissingChunks, MissingChunks.End(builder))
    if kind == "Command":
        argument = builder.CreateString(values.get("argument", "")[:64])
        Command.Start(builder)
        Command.AddCommandId(builder, values["command_id"])
        Command.AddKind(builder, values["kind"])
        Command.AddArgument(builder, argument)
        return _finish(builder, envelope, Message.Command, Command.End(builder))
    raise ValueError(f"encode_simple: no message {kind!r}")


_READERS = {
    Message.Challenge: ("Challenge", Challenge.Challenge),
    Message.Welcome: ("Welcome", Welcome.Welcome),
    Message.Reject: ("Reject", Reject.Reject),
    Message.MeshChunk: ("MeshChunk", MeshChunk.MeshChunk),
    Message.ContactModel: ("ContactModel", ContactModel.ContactModel),
    Message.ProxyState: ("ProxyState", ProxyState.ProxyState),
    Message.VertexFrameChunk: ("VertexFrameChunk", VertexFrameChunk.VertexFrameChunk),
    Message.Stats: ("Stats", Stats.Stats),
    Message.CommandResult: ("CommandResult", CommandResult.CommandResult),
    Message.Ping: ("Ping", Ping.Ping),
    Message.Pong: ("Pong", Pong.Pong),
    Message.Goodbye: ("Goodbye", Goodbye.Goodbye),
}


def decode(data):
    """A Received, or None for what is not a well-formed hapfem datagram of a message a client
    reads. (The generated Python code does not verify buffers: the size prefix, identifier and
    length are checked here, and any exception while reading means a bad datagram.)"""
    if len(data) < 12 or len(data) > MAX_DATAGRAM_BYTES or data[8:12] != b"HAPF":
        return None
    if int.from_bytes(data[:4], "little") != len(data) - 4:
        return None
    try:
        d = Datagram.Datagram.GetRootAs(data, 4)
        e = d.Envelope()
        envelope = EnvelopeFields(e.SessionId(), e.Channel(), e.Sequence(), e.SendTimeNs(),
                                  e.EchoChannel(), e.EchoSequence(), e.EchoSendTimeNs(),
                                  e.EchoHoldNs(), e.ControlAck())
        known = _READERS.get(d.MessageType())
        if known is None:
            return Received(envelope, "Other")
        name, reader_class = known
        reader = reader_class()
        table = d.Message()
        reader.Init(table.Bytes, table.Pos)
        return Received(envelope, name, reader)
    except Exception:  # noqa: BLE001 - any failure to read is a bad datagram
        return None


def _vec(v):
    return (v.X(), v.Y(), v.Z())


def contact_of(model):
    """A Contact from a ContactModel reader."""
    pose = model.Pose()
    k = model.StiffnessNPerM()
    return Contact(model.PoseSequence(), _vec(pose.PositionM(Vec3.Vec3())), _vec(model.ForceN()),
                   _vec(model.TorqueNM()), tuple(k.M()),
                   model.ValidityRadiusM(), model.ValidForNs(), model.Flags(), model.SimTick(),
                   model.ContactsLength())
