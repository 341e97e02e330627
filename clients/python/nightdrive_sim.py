"""Client for the nightdrive simulator protocol, versions 1 and 2 (docs/sim-protocol.md).

Standard library only (``socket`` and ``struct``; CRC-32 is written out below). Written from the
byte table in docs/sim-protocol.md, independently of the Rust implementation; Rust tests
(crates/nightdrive/tests/system/python_client.rs) decode what this module sends, binary and JSON.

The server answers a frame request with a binary frame_ack, also when the request was JSON. A
request it drops (corrupt, duplicate, out of order) gets no reply: ``request_frame`` returns None
when its timeout passes, and a new call sends a new request with a new sequence number.

Frames and angles (docs/conventions.md): world x east, y north, z up; vehicle x forward, y left,
z up; yaw/pitch/roll in degrees, positive yaw left, positive pitch nose down.

    import nightdrive_sim as nd
    c = nd.Client(("127.0.0.1", 47800))
    c.send_pose(x=0.0, y=0.0, z=0.0, yaw_deg=90.0, speed_mps=10.0)
    c.send_lamps([nd.Lamp(index=0, on=True, dim=1.0), nd.Lamp(index=1, on=True)])
    ack = c.request_frame(timeout_s=1.0)

Version 2 (adaptive driving beam) adds segment levels of a matrix lamp, pixel frames of a pixel
lamp (sent in chunks, one byte a pixel) and a detection list for the server's glare-free high
beam; version-1 messages are sent as version 1, as before:

    c.send_segment_levels(lamp=2, levels=[1.0] * 40 + [0.0] * 4 + [1.0] * 40)
    c.send_pixel_frame(lamp=4, width=1600, height=800, pixels=nd.transmission_bytes(values))
    c.send_detections([(1, 98.1, 2.12, 1.2), (1, 100.7, 2.45, 0.65)], frame=nd.FRAME_VEHICLE)
"""

import base64

import json
import socket
import struct
import time

MAGIC = b"NDSL"
VERSION = 1  # the version of the version-1 messages
VERSION_2 = 2  # ... and of the adaptive-beam messages
HEADER = struct.Struct("<4sHBBIQHH")  # magic, version, type, flags, sequence, timestamp_us, payload_len, reserved
FLAG_STREAM_RESET = 0x01

VEHICLE_POSE, LAMP_STATE, HEAD_POSE, FRAME_REQUEST, FRAME_ACK = 1, 2, 3, 4, 5
SEGMENT_LEVELS, PIXEL_CHUNK, DETECTIONS = 6, 7, 8
_V2_TYPES = (SEGMENT_LEVELS, PIXEL_CHUNK, DETECTIONS)
FRAME_WORLD, FRAME_VEHICLE, FRAME_ROOM = 0, 1, 2
OWN_VEHICLE = 0
MAX_LAMPS_PER_MESSAGE = 48
ALL_SEGMENTS = (1 << 64) - 1
MAX_SEGMENTS = 1024
MAX_PIXEL_SIDE = 8192
MAX_PIXEL_FRAME_PX = 1 << 25
MAX_PIXEL_CHUNK_PX = 65000
DEFAULT_CHUNK_PX = 1200  # fits a 1500-byte Ethernet frame with the headers
MAX_DETECTION_POINTS = 256
MAX_DETECTION_AGE_US = 10_000_000

_POSE = struct.Struct("<I3d5f")
_LAMP_HEAD = struct.Struct("<IHH")
_LAMP = struct.Struct("<HBBfffQ")
_HEAD = struct.Struct("<B3x3d")
_REQUEST = struct.Struct("<I")
_ACK = struct.Struct("<IIQQII")
_LEVELS_HEAD = struct.Struct("<IHH")
_CHUNK_HEAD = struct.Struct("<IHBxIHHIHH")  # vehicle, lamp, encoding, reserved, frame_id, w, h, chunk_px, index, count
_DETECTIONS_HEAD = struct.Struct("<HBxI")
_POINT = struct.Struct("<I4x3d")


def _crc32_table():
    table = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ 0xEDB88320 if c & 1 else c >> 1
        table.append(c)
    return table


_CRC_TABLE = _crc32_table()


def crc32(data):
    """CRC-32 (IEEE 802.3 / ISO-HDLC): reflected, poly 0xEDB88320, init and xor-out 0xFFFFFFFF."""
    c = 0xFFFFFFFF
    for b in data:
        c = _CRC_TABLE[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


class Lamp:
    """Commanded state of one lamp (index = position in the vehicle's lamp list)."""

    def __init__(self, index, on=True, dim=1.0, aim_yaw_deg=0.0, aim_pitch_deg=0.0, segment_mask=ALL_SEGMENTS):
        self.index = index
        self.on = on
        self.dim = dim
        self.aim_yaw_deg = aim_yaw_deg
        self.aim_pitch_deg = aim_pitch_deg
        self.segment_mask = segment_mask


class FrameAck:
    def __init__(self, request_id, applied_count, frame_index, checksum, latency_us, dropped_count):
        self.request_id = request_id
        self.applied_count = applied_count
        self.frame_index = frame_index
        self.checksum = checksum
        self.latency_us = latency_us
        self.dropped_count = dropped_count

    def __repr__(self):
        return "FrameAck(%r)" % (self.__dict__,)


class ProtocolError(ValueError):
    pass


def version_of(msg_type):
    """The version a message is written with: 2 for the adaptive-beam messages, else 1."""
    return VERSION_2 if msg_type in _V2_TYPES else VERSION


def pack(msg_type, payload, sequence, timestamp_us=0, flags=0):
    """A complete binary datagram: header, payload, CRC-32 trailer."""
    head = HEADER.pack(MAGIC, version_of(msg_type), msg_type, flags, sequence & 0xFFFFFFFF, timestamp_us, len(payload), 0)
    body = head + payload
    return body + struct.pack("<I", crc32(body))


def pose_payload(vehicle, x, y, z, yaw_deg, pitch_deg=0.0, roll_deg=0.0, speed_mps=0.0, steering_deg=0.0):
    return _POSE.pack(vehicle, x, y, z, yaw_deg, pitch_deg, roll_deg, speed_mps, steering_deg)


def lamps_payload(vehicle, lamps):
    if len(lamps) > MAX_LAMPS_PER_MESSAGE:
        raise ProtocolError("at most %d lamps per message" % MAX_LAMPS_PER_MESSAGE)
    out = _LAMP_HEAD.pack(vehicle, len(lamps), 0)
    for l in lamps:
        out += _LAMP.pack(l.index, 1 if l.on else 0, 0, l.dim, l.aim_yaw_deg, l.aim_pitch_deg, l.segment_mask)
    return out


def head_payload(frame, x, y, z):
    return _HEAD.pack(frame, x, y, z)


def request_payload(request_id):
    return _REQUEST.pack(request_id)


def segment_levels_payload(vehicle, lamp, levels):
    """Version 2: every segment's level (0-1, module order) of matrix lamp `lamp`."""
    if not 1 <= len(levels) <= MAX_SEGMENTS:
        raise ProtocolError("1 to %d segment levels" % MAX_SEGMENTS)
    if any(not 0.0 <= v <= 1.0 for v in levels):
        raise ProtocolError("segment levels must be within [0, 1]")
    return _LEVELS_HEAD.pack(vehicle, lamp, len(levels)) + struct.pack("<%df" % len(levels), *levels)


def transmission_bytes(values):
    """Transmissions 0-1 (row-major, row 0 at the top) as the one byte a pixel of a pixel frame."""
    out = bytearray(len(values))
    for i, v in enumerate(values):
        if not 0.0 <= v <= 1.0:
            raise ProtocolError("transmission %r at pixel %d is outside [0, 1]" % (v, i))
        out[i] = int(v * 255.0 + 0.5)
    return bytes(out)


def pixel_chunks(vehicle, lamp, frame_id, width, height, pixels, chunk_px=DEFAULT_CHUNK_PX):
    """Version 2: the (header fields, data) of every chunk of one pixel frame: `pixels` is
    width x height bytes (transmission = value / 255), cut into chunks of chunk_px pixels."""
    if not (1 <= width <= MAX_PIXEL_SIDE and 1 <= height <= MAX_PIXEL_SIDE and width * height <= MAX_PIXEL_FRAME_PX):
        raise ProtocolError("a pixel frame is 1-%d pixels a side, at most %d pixels" % (MAX_PIXEL_SIDE, MAX_PIXEL_FRAME_PX))
    if len(pixels) != width * height:
        raise ProtocolError("%d bytes for a %d x %d frame" % (len(pixels), width, height))
    if not 1 <= chunk_px <= MAX_PIXEL_CHUNK_PX:
        raise ProtocolError("chunk_px must be 1-%d" % MAX_PIXEL_CHUNK_PX)
    n = width * height
    count = (n + chunk_px - 1) // chunk_px
    if count > 0xFFFF:
        raise ProtocolError("%d chunks (at most 65535): use larger chunks" % count)
    out = []
    for k in range(count):
        head = _CHUNK_HEAD.pack(vehicle, lamp, 0, frame_id & 0xFFFFFFFF, width, height, chunk_px, k, count)
        out.append((head, bytes(pixels[k * chunk_px : (k + 1) * chunk_px])))
    return out


def detections_payload(points, frame=FRAME_VEHICLE, age_us=0):
    """Version 2: points to keep out of the beam, [(road user id, x, y, z), ...] in `frame`
    (FRAME_WORLD or FRAME_VEHICLE), seen age_us before sending."""
    if frame not in (FRAME_WORLD, FRAME_VEHICLE):
        raise ProtocolError("detections are in the world or the own vehicle's frame")
    if len(points) > MAX_DETECTION_POINTS:
        raise ProtocolError("at most %d detected points" % MAX_DETECTION_POINTS)
    if not 0 <= age_us <= MAX_DETECTION_AGE_US:
        raise ProtocolError("age_us must be 0-%d" % MAX_DETECTION_AGE_US)
    out = _DETECTIONS_HEAD.pack(len(points), frame, age_us)
    for pid, x, y, z in points:
        out += _POINT.pack(pid, x, y, z)
    return out


def unpack(datagram):
    """Decodes a binary datagram into (msg_type, flags, sequence, timestamp_us, payload bytes)."""
    if len(datagram) < HEADER.size + 4:
        raise ProtocolError("truncated: %d bytes" % len(datagram))
    magic, version, msg_type, flags, seq, ts, n, _ = HEADER.unpack_from(datagram, 0)
    if magic != MAGIC:
        raise ProtocolError("bad magic %r" % (magic,))
    if version not in (VERSION, VERSION_2):
        raise ProtocolError("unknown version %d" % version)
    if len(datagram) != HEADER.size + n + 4:
        raise ProtocolError("length mismatch")
    (stored,) = struct.unpack_from("<I", datagram, HEADER.size + n)
    if stored != crc32(datagram[: HEADER.size + n]):
        raise ProtocolError("bad checksum")
    return msg_type, flags, seq, ts, datagram[HEADER.size : HEADER.size + n]


def decode_ack(datagram):
    """A FrameAck from a binary datagram (or ProtocolError)."""
    msg_type, _, _, _, payload = unpack(datagram)
    if msg_type != FRAME_ACK or len(payload) != _ACK.size:
        raise ProtocolError("not a frame ack")
    return FrameAck(*_ACK.unpack(payload))


class Client:
    """Sends to a nightdrive server; sequence numbers per stream (type, vehicle)."""

    def __init__(self, address, json_lines=False):
        self.address = address
        self.json_lines = json_lines
        family = socket.AF_INET6 if ":" in address[0] else socket.AF_INET
        self.sock = socket.socket(family, socket.SOCK_DGRAM)
        self.sock.bind(("::1" if family == socket.AF_INET6 else "127.0.0.1", 0))
        self._seq = {}
        self._next_request = 1
        self._next_frame = {}
        self._t0 = time.monotonic()

    def close(self):
        self.sock.close()

    def _header(self, msg_type, vehicle):
        key = (msg_type, vehicle)
        if key in self._seq:
            self._seq[key] = (self._seq[key] + 1) & 0xFFFFFFFF
            flags = 0
        else:
            self._seq[key] = 0
            flags = FLAG_STREAM_RESET
        ts = int((time.monotonic() - self._t0) * 1e6)
        return self._seq[key], ts, flags

    def _send(self, msg_type, vehicle, payload, fields):
        seq, ts, flags = self._header(msg_type, vehicle)
        if self.json_lines:
            obj = {"v": version_of(msg_type), "seq": seq, "t_us": ts}
            if flags & FLAG_STREAM_RESET:
                obj["reset"] = True
            obj.update(fields)
            data = json.dumps(obj).encode()
        else:
            data = pack(msg_type, payload, seq, ts, flags)
        self.sock.sendto(data, self.address)
        return data

    def send_pose(self, x, y, z, yaw_deg, pitch_deg=0.0, roll_deg=0.0, speed_mps=0.0, steering_deg=0.0, vehicle=OWN_VEHICLE):
        fields = {
            "type": "vehicle_pose", "vehicle": vehicle, "position_m": [x, y, z], "yaw_deg": yaw_deg,
            "pitch_deg": pitch_deg, "roll_deg": roll_deg, "speed_mps": speed_mps, "steering_deg": steering_deg,
        }
        payload = pose_payload(vehicle, x, y, z, yaw_deg, pitch_deg, roll_deg, speed_mps, steering_deg)
        return self._send(VEHICLE_POSE, vehicle, payload, fields)

    def send_lamps(self, lamps, vehicle=OWN_VEHICLE):
        fields = {
            "type": "lamp_state", "vehicle": vehicle,
            "lamps": [
                {"index": l.index, "on": bool(l.on), "dim": l.dim, "aim_yaw_deg": l.aim_yaw_deg,
                 "aim_pitch_deg": l.aim_pitch_deg, "segment_mask": l.segment_mask}
                for l in lamps
            ],
        }
        return self._send(LAMP_STATE, vehicle, lamps_payload(vehicle, lamps), fields)

    def send_head(self, x, y, z, frame=FRAME_VEHICLE):
        name = {FRAME_WORLD: "world", FRAME_VEHICLE: "vehicle", FRAME_ROOM: "room"}[frame]
        fields = {"type": "head_pose", "frame": name, "position_m": [x, y, z]}
        return self._send(HEAD_POSE, OWN_VEHICLE, head_payload(frame, x, y, z), fields)

    def send_segment_levels(self, lamp, levels, vehicle=OWN_VEHICLE):
        """Version 2: the level (0-1) of every segment of matrix lamp `lamp`, in module order."""
        payload = segment_levels_payload(vehicle, lamp, levels)
        fields = {"type": "segment_levels", "vehicle": vehicle, "lamp": lamp, "levels": list(levels)}
        return self._send(SEGMENT_LEVELS, vehicle, payload, fields)

    def send_pixel_frame(self, lamp, width, height, pixels, chunk_px=DEFAULT_CHUNK_PX, vehicle=OWN_VEHICLE, frame_id=None):
        """Version 2: one transmission image of pixel lamp `lamp` (width x height bytes, see
        transmission_bytes), in chunks; returns the frame id (by default one more than the
        lamp's last). The server applies it once every chunk has arrived."""
        if frame_id is None:
            frame_id = self._next_frame.get((vehicle, lamp), 0)
        self._next_frame[(vehicle, lamp)] = (frame_id + 1) & 0xFFFFFFFF
        for head, data in pixel_chunks(vehicle, lamp, frame_id, width, height, pixels, chunk_px):
            _, _, _, _, w, h, cpx, k, count = _CHUNK_HEAD.unpack(head)
            fields = {
                "type": "pixel_chunk", "vehicle": vehicle, "lamp": lamp, "encoding": 0, "frame_id": frame_id,
                "width": w, "height": h, "chunk_px": cpx, "chunk_index": k, "chunk_count": count,
                "data": base64.b64encode(data).decode("ascii"),
            }
            self._send(PIXEL_CHUNK, vehicle, head + data, fields)
        return frame_id

    def send_detections(self, points, frame=FRAME_VEHICLE, age_us=0):
        """Version 2: the road users a detector sees, [(id, x, y, z), ...] in `frame`, seen
        age_us before now (for serve --adb; the law holds each road user a while)."""
        payload = detections_payload(points, frame, age_us)
        fields = {
            "type": "detections", "frame": {FRAME_WORLD: "world", FRAME_VEHICLE: "vehicle"}[frame], "age_us": age_us,
            "points": [{"id": pid, "position_m": [x, y, z]} for pid, x, y, z in points],
        }
        return self._send(DETECTIONS, OWN_VEHICLE, payload, fields)

    def send_request(self, request_id):
        """Sends a frame request without waiting for its ack (see wait_ack)."""
        fields = {"type": "frame_request", "request_id": request_id}
        return self._send(FRAME_REQUEST, OWN_VEHICLE, request_payload(request_id), fields)

    def request_frame(self, timeout_s=1.0):
        """Sends a frame request and waits for its ack; None on timeout."""
        rid = self._next_request
        self._next_request = (self._next_request + 1) & 0xFFFFFFFF
        self.send_request(rid)
        return self.wait_ack(rid, timeout_s)

    def wait_ack(self, request_id, timeout_s=1.0):
        """Waits for the ack of request_id (other datagrams are skipped); None on timeout."""
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            self.sock.settimeout(left)
            try:
                data, _ = self.sock.recvfrom(2048)
            except socket.timeout:
                return None
            except ConnectionRefusedError:
                time.sleep(0.005)
                continue
            try:
                ack = decode_ack(data)
            except ProtocolError:
                continue
            if ack.request_id == request_id:
                return ack
