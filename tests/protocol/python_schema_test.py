#!/usr/bin/python3
"""The Python code flatc generates from protocol/hapfem.fbs, on Debian's python3-flatbuffers:
builds a Ping datagram and reads it back. Usage: python_schema_test.py GENERATED_PYTHON_DIR"""
import sys

sys.path.insert(0, sys.argv[1])

import flatbuffers  # noqa: E402
from hapfem.wire import Datagram, Envelope, Message, Ping  # noqa: E402
from hapfem.wire.Channel import Channel  # noqa: E402

builder = flatbuffers.Builder(256)
Ping.Start(builder)
ping = Ping.End(builder)
Envelope.Start(builder)
Envelope.AddVersion(builder, 1)
Envelope.AddChannel(builder, Channel.Control)
Envelope.AddSequence(builder, 5)
Envelope.AddSendTimeNs(builder, 123456789)
envelope = Envelope.End(builder)
Datagram.Start(builder)
Datagram.AddEnvelope(builder, envelope)
Datagram.AddMessageType(builder, Message.Message.Ping)
Datagram.AddMessage(builder, ping)
builder.FinishSizePrefixed(Datagram.End(builder), b"HAPF")
data = bytes(builder.Output())

assert data[8:12] == b"HAPF", data[:12]
assert int.from_bytes(data[:4], "little") == len(data) - 4
d = Datagram.Datagram.GetRootAs(data, 4)
assert d.Envelope().Version() == 1
assert d.Envelope().Sequence() == 5
assert d.Envelope().SendTimeNs() == 123456789
assert d.MessageType() == Message.Message.Ping
print(f"python: ping datagram of {len(data)} bytes round-trips")
