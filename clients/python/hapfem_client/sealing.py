"""The sealed mode (docs/PROTOCOL.md section 11) on Debian's python3-nacl (PyNaCl): every
datagram an AEAD box, handshake datagrams under a key derived from the pre-shared key, session
datagrams under per-session keys from an X25519 exchange, with a replay window. The same
construction as protocol/sealing.cc, byte for byte.

PyNaCl 1.5 has no crypto_kdf; libsodium's crypto_kdf_derive_from_key is BLAKE2b of nothing,
keyed with the master key, with the subkey id (little-endian) as its salt and the context as
its personalisation, which PyNaCl does expose.
"""
import os
import stat
import struct

try:
    from nacl import bindings as _sodium
except ImportError:  # pragma: no cover - only the sealed mode needs it
    _sodium = None

MAGIC = b"HFSL"
HANDSHAKE, SESSION = 1, 2
HEADER_BYTES = 13            # magic, kind, id (session id, or a handshake's key id)
HANDSHAKE_NONCE_BYTES = 24
SESSION_NONCE_BYTES = 8      # the counter, little-endian; the AEAD's nonce is it + 4 zeros
TAG_BYTES = 16
REPLAY_WINDOW = 2048
_KDF_CONTEXT = b"hapfemHS"
_SESSION_LABEL = b"hapfem session key\0"  # with the C string's terminating zero


class SealingError(RuntimeError):
    pass


def _need_nacl():
    if _sodium is None:
        raise SealingError("the sealed mode needs PyNaCl (Debian's python3-nacl)")


def read_key_file(path):
    """The 32-byte pre-shared key from a file of 64 hex digits that only its owner may read."""
    where = f"{path}: "
    try:
        info = os.stat(path)
    except OSError:
        raise SealingError(where + "cannot open key file") from None
    if not stat.S_ISREG(info.st_mode):
        raise SealingError(where + "the key file is not a regular file")
    if info.st_mode & 0o077:
        raise SealingError(where + "the key file may be read by others than its owner (chmod 600 it)")
    with open(path, encoding="ascii", errors="replace") as f:
        text = f.read().rstrip("\r\n")
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != 32 or len(text) != 64:
        raise SealingError(where + "a key file holds 64 hexadecimal digits (32 bytes)")
    return key


def _header(kind, session_id):
    return MAGIC + bytes([kind]) + struct.pack("<Q", session_id)


def read_header(data):
    """(kind, session id) of a sealed datagram, or None if it is not one."""
    if len(data) < HEADER_BYTES or data[:4] != MAGIC:
        return None
    return data[4], struct.unpack_from("<Q", data, 5)[0]


def _kdf(pre_shared_key, subkey_id, length):
    """crypto_kdf_derive_from_key(length, subkey_id, "hapfemHS", pre_shared_key)."""
    _need_nacl()
    salt = struct.pack("<Q", subkey_id) + bytes(8)
    person = _KDF_CONTEXT + bytes(8)
    return _sodium.crypto_generichash_blake2b_salt_personal(
        b"", digest_size=length, key=pre_shared_key, salt=salt, person=person)


def key_id(pre_shared_key):
    """The key's id in the sealed handshake header (protocol::KeyId): subkey 2, never 0."""
    kid = struct.unpack_from("<Q", _kdf(pre_shared_key, 2, 16))[0]
    return kid or 1


class HandshakeSealer:
    """XChaCha20-Poly1305 under crypto_kdf(pre-shared key, 1, "hapfemHS"), a random nonce,
    the key's id in the header."""

    def __init__(self, pre_shared_key):
        self._key = _kdf(pre_shared_key, 1, 32)
        self._key_id = key_id(pre_shared_key)

    def seal(self, plain):
        ad = _header(HANDSHAKE, self._key_id) + os.urandom(HANDSHAKE_NONCE_BYTES)
        return ad + _sodium.crypto_aead_xchacha20poly1305_ietf_encrypt(
            plain, ad, ad[HEADER_BYTES:], self._key)

    def open(self, sealed):
        """The plain datagram, or None if it does not open."""
        ad_bytes = HEADER_BYTES + HANDSHAKE_NONCE_BYTES
        if len(sealed) < ad_bytes + TAG_BYTES:
            return None
        ad = bytes(sealed[:ad_bytes])
        try:
            return _sodium.crypto_aead_xchacha20poly1305_ietf_decrypt(
                bytes(sealed[ad_bytes:]), ad, ad[HEADER_BYTES:], self._key)
        except Exception:  # nacl.exceptions.CryptoError: forged or changed
            return None


def key_pair():
    """A fresh X25519 key pair (public, secret) for one session."""
    _need_nacl()
    return _sodium.crypto_kx_keypair()


def client_session_keys(public, secret, server_public, pre_shared_key):
    """(send, receive) keys: each direction's exchanged key, BLAKE2b keyed with the PSK."""
    rx, tx = _sodium.crypto_kx_client_session_keys(public, secret, bytes(server_public))

    def mix(exchanged):
        return _sodium.crypto_generichash_blake2b_salt_personal(
            _SESSION_LABEL + exchanged, digest_size=32, key=pre_shared_key)
    return mix(tx), mix(rx)


class SessionSealer:
    """ChaCha20-Poly1305 (IETF) per direction; the nonce a counter from 1; a replay window."""

    def __init__(self, session_id, send_key, receive_key):
        self._id, self._send, self._receive = session_id, send_key, receive_key
        self._next = 1
        self._newest = 0
        self._seen = set()  # counters within REPLAY_WINDOW of the newest that opened

    @staticmethod
    def _nonce(counter_bytes):
        return counter_bytes + bytes(4)

    def seal(self, plain):
        counter = struct.pack("<Q", self._next)
        self._next += 1
        ad = _header(SESSION, self._id) + counter
        return ad + _sodium.crypto_aead_chacha20poly1305_ietf_encrypt(
            plain, ad, self._nonce(counter), self._send)

    def open(self, sealed):
        """The plain datagram, or None: not this session's, replayed, or forged."""
        header = read_header(sealed)
        ad_bytes = HEADER_BYTES + SESSION_NONCE_BYTES
        if header != (SESSION, self._id) or len(sealed) < ad_bytes + TAG_BYTES:
            return None
        counter = struct.unpack_from("<Q", sealed, HEADER_BYTES)[0]
        if counter == 0 or counter in self._seen or self._newest - counter >= REPLAY_WINDOW:
            return None
        ad = bytes(sealed[:ad_bytes])
        try:
            plain = _sodium.crypto_aead_chacha20poly1305_ietf_decrypt(
                bytes(sealed[ad_bytes:]), ad, self._nonce(ad[HEADER_BYTES:]), self._receive)
        except Exception:  # forged or changed: not remembered
            return None
        self._newest = max(self._newest, counter)
        self._seen.add(counter)
        if len(self._seen) > 2 * REPLAY_WINDOW:  # forget what fell out of the window, now and then
            self._seen = {c for c in self._seen if self._newest - c < REPLAY_WINDOW}
        return plain
