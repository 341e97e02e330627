"""Tests for nightdrive_sim (run: cd clients/python && python3 -m unittest)."""

import json
import socket
import struct
import threading
import unittest

import nightdrive_sim as nd


class Crc(unittest.TestCase):
    def test_check_value(self):
        # The CRC-32/ISO-HDLC check value from the catalogue of CRC parameters.
        self.assertEqual(nd.crc32(b"123456789"), 0xCBF43926)
        self.assertEqual(nd.crc32(b""), 0)


class Layout(unittest.TestCase):
    """Byte offsets against the table in docs/sim-protocol.md."""

    def test_header(self):
        b = nd.pack(nd.FRAME_REQUEST, nd.request_payload(0xAABBCCDD), 0x04030201, 0x0C0B0A0908070605, flags=1)
        self.assertEqual(len(b), 24 + 4 + 4)
        self.assertEqual(b[0:4], b"NDSL")
        self.assertEqual(b[4:6], bytes([1, 0]))
        self.assertEqual(b[6], 4)
        self.assertEqual(b[7], 1)
        self.assertEqual(b[8:12], bytes([1, 2, 3, 4]))
        self.assertEqual(b[12:20], bytes([5, 6, 7, 8, 9, 10, 11, 12]))
        self.assertEqual(b[20:22], bytes([4, 0]))
        self.assertEqual(b[22:24], bytes([0, 0]))
        self.assertEqual(b[24:28], bytes([0xDD, 0xCC, 0xBB, 0xAA]))
        self.assertEqual(struct.unpack("<I", b[28:32])[0], nd.crc32(b[:28]))

    def test_pose_and_lamps(self):
        p = nd.pose_payload(0, 12.5, -3.25, 0.0, 90.0, speed_mps=13.5, steering_deg=-4.0)
        self.assertEqual(len(p), 48)
        self.assertEqual(struct.unpack("<d", p[4:12])[0], 12.5)
        self.assertEqual(struct.unpack("<f", p[28:32])[0], 90.0)
        self.assertEqual(struct.unpack("<f", p[40:44])[0], 13.5)
        l = nd.lamps_payload(7, [nd.Lamp(3, on=False, dim=0.5, segment_mask=0b1011)])
        self.assertEqual(len(l), 8 + 24)
        self.assertEqual(struct.unpack("<IHH", l[:8]), (7, 1, 0))
        self.assertEqual(struct.unpack("<H", l[8:10])[0], 3)
        self.assertEqual(l[10], 0)
        self.assertEqual(struct.unpack("<f", l[12:16])[0], 0.5)
        self.assertEqual(struct.unpack("<Q", l[24:32])[0], 0b1011)
        self.assertEqual(len(nd.head_payload(nd.FRAME_ROOM, 0.0, 0.1, 1.2)), 28)

    def test_corruption_is_refused(self):
        good = nd.pack(nd.VEHICLE_POSE, nd.pose_payload(0, 1.0, 2.0, 0.0, 0.0), 5)
        self.assertEqual(nd.unpack(good)[0], nd.VEHICLE_POSE)
        for pos in range(len(good)):
            bad = bytearray(good)
            bad[pos] ^= 0x10
            with self.assertRaises(nd.ProtocolError):
                nd.unpack(bytes(bad))
        with self.assertRaises(nd.ProtocolError):
            nd.unpack(good[:-1])


class Version2(unittest.TestCase):
    """The adaptive-beam messages against the tables of docs/sim-protocol.md (Version 2)."""

    def test_segment_levels(self):
        p = nd.segment_levels_payload(0, 2, [1.0, 0.0, 0.25])
        self.assertEqual(len(p), 8 + 3 * 4)
        self.assertEqual(struct.unpack("<IHH", p[:8]), (0, 2, 3))
        self.assertEqual(struct.unpack("<3f", p[8:]), (1.0, 0.0, 0.25))
        b = nd.pack(nd.SEGMENT_LEVELS, p, 1)
        self.assertEqual(b[4:6], bytes([2, 0]))
        self.assertEqual(b[6], 6)
        with self.assertRaises(nd.ProtocolError):
            nd.segment_levels_payload(0, 2, [1.5])
        with self.assertRaises(nd.ProtocolError):
            nd.segment_levels_payload(0, 2, [])

    def test_pixel_chunks_cover_the_frame_once(self):
        pixels = nd.transmission_bytes([(i % 11) / 10.0 for i in range(40 * 20)])
        self.assertEqual(pixels[:3], bytes([0, 26, 51]))
        chunks = nd.pixel_chunks(0, 4, 9, 40, 20, pixels, chunk_px=300)
        self.assertEqual(len(chunks), 3)
        self.assertEqual([len(d) for _, d in chunks], [300, 300, 200])
        self.assertEqual(b"".join(d for _, d in chunks), pixels)
        head = chunks[2][0]
        self.assertEqual(len(head), 24)
        self.assertEqual(struct.unpack("<IHBBIHHIHH", head), (0, 4, 0, 0, 9, 40, 20, 300, 2, 3))
        b = nd.pack(nd.PIXEL_CHUNK, head + chunks[2][1], 0)
        self.assertEqual(len(b), 24 + 24 + 200 + 4)
        self.assertEqual(nd.unpack(b)[0], nd.PIXEL_CHUNK)
        # 1600 x 800 at the default 1200 pixels a chunk: 1067 datagrams of at most 1252 bytes.
        big = nd.pixel_chunks(0, 4, 1, 1600, 800, bytes(1600 * 800))
        self.assertEqual(len(big), 1067)
        self.assertLessEqual(max(24 + len(h) + len(d) + 4 for h, d in big), 1252)
        for bad in [dict(pixels=pixels[1:]), dict(chunk_px=0), dict(chunk_px=nd.MAX_PIXEL_CHUNK_PX + 1)]:
            args = dict(pixels=pixels, chunk_px=300)
            args.update(bad)
            with self.assertRaises(nd.ProtocolError):
                nd.pixel_chunks(0, 4, 9, 40, 20, **args)
        with self.assertRaises(nd.ProtocolError):
            nd.transmission_bytes([1.5])

    def test_detections(self):
        p = nd.detections_payload([(1, 98.5, 2.0, 1.2), (1, 100.0, 2.5, 0.65)], nd.FRAME_VEHICLE, 50000)
        self.assertEqual(len(p), 8 + 2 * 32)
        self.assertEqual(struct.unpack("<HBBI", p[:8]), (2, 1, 0, 50000))
        self.assertEqual(struct.unpack("<II3d", p[8:40]), (1, 0, 98.5, 2.0, 1.2))
        with self.assertRaises(nd.ProtocolError):
            nd.detections_payload([], nd.FRAME_ROOM)

    def test_json_and_versions(self):
        sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sink.bind(("127.0.0.1", 0))
        c = nd.Client(sink.getsockname(), json_lines=True)
        lv = json.loads(c.send_segment_levels(2, [1.0, 0.5]))
        det = json.loads(c.send_detections([(3, 50.0, 1.75, 1.2)], age_us=10))
        pose = json.loads(c.send_pose(0.0, 0.0, 0.0, 0.0))
        c.close()
        sink.close()
        self.assertEqual((lv["v"], lv["type"], lv["lamp"], lv["levels"]), (2, "segment_levels", 2, [1.0, 0.5]))
        self.assertEqual(set(lv) - Json.HEADER, {"vehicle", "lamp", "levels"})
        self.assertEqual(set(det) - Json.HEADER, {"frame", "age_us", "points"})
        self.assertEqual(det["points"], [{"id": 3, "position_m": [50.0, 1.75, 1.2]}])
        self.assertEqual(pose["v"], 1)


class Json(unittest.TestCase):
    """The JSON form names exactly the fields of docs/sim-protocol.md ("JSON form")."""

    HEADER = {"v", "seq", "t_us", "reset", "type"}
    FIELDS = {
        "vehicle_pose": {"vehicle", "position_m", "yaw_deg", "pitch_deg", "roll_deg", "speed_mps", "steering_deg"},
        "lamp_state": {"vehicle", "lamps"},
        "head_pose": {"frame", "position_m"},
        "frame_request": {"request_id"},
    }
    LAMP = {"index", "on", "dim", "aim_yaw_deg", "aim_pitch_deg", "segment_mask"}

    def test_fields(self):
        sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sink.bind(("127.0.0.1", 0))
        c = nd.Client(sink.getsockname(), json_lines=True)
        sent = [
            c.send_pose(1.0, 2.0, 0.0, 45.0),
            c.send_lamps([nd.Lamp(0), nd.Lamp(1, on=False)]),
            c.send_head(0.0, 0.1, 1.2),
            c.send_request(5),
            c.send_request(6),
        ]
        c.close()
        sink.close()
        for data in sent:
            obj = json.loads(data)
            self.assertEqual(obj["v"], 1)
            self.assertEqual(set(obj) - self.HEADER, self.FIELDS[obj["type"]], obj)
            self.assertIsInstance(obj["seq"], int)
        self.assertTrue(json.loads(sent[3])["reset"])
        self.assertNotIn("reset", json.loads(sent[4]))
        for lamp in json.loads(sent[1])["lamps"]:
            self.assertEqual(set(lamp), self.LAMP)
            self.assertIsInstance(lamp["segment_mask"], int)
            self.assertIsInstance(lamp["on"], bool)


class Loopback(unittest.TestCase):
    """A stand-in server in a thread: it decodes what the client sends and acks a request."""

    def test_send_and_ack(self):
        srv = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        srv.bind(("127.0.0.1", 0))
        srv.settimeout(5.0)
        got = []

        def serve():
            for _ in range(4):
                data, addr = srv.recvfrom(2048)
                got.append(data)
                if data.startswith(b"NDSL"):
                    msg_type, _, _, _, payload = nd.unpack(data)
                    if msg_type == nd.FRAME_REQUEST:
                        (rid,) = struct.unpack("<I", payload)
                        ack = struct.pack("<IIQQII", rid, 3, 0, 0xDEADBEEF, 17, 0)
                        srv.sendto(nd.pack(nd.FRAME_ACK, ack, 0), addr)

        t = threading.Thread(target=serve)
        t.start()
        c = nd.Client(srv.getsockname())
        c.send_pose(1.0, 2.0, 0.0, 45.0, speed_mps=3.0)
        c.json_lines = True
        c.send_lamps([nd.Lamp(0, dim=0.5)])
        c.json_lines = False
        c.send_head(0.0, 0.1, 1.2, frame=nd.FRAME_ROOM)
        ack = c.request_frame(timeout_s=5.0)
        t.join()
        c.close()
        srv.close()
        self.assertIsNotNone(ack)
        self.assertEqual((ack.request_id, ack.checksum, ack.latency_us), (1, 0xDEADBEEF, 17))
        msg_type, flags, seq, _, payload = nd.unpack(got[0])
        self.assertEqual((msg_type, flags, seq), (nd.VEHICLE_POSE, nd.FLAG_STREAM_RESET, 0))
        self.assertEqual(struct.unpack("<I3d5f", payload)[1:5], (1.0, 2.0, 0.0, 45.0))
        obj = json.loads(got[1])
        self.assertEqual((obj["v"], obj["type"], obj["lamps"][0]["dim"], obj["reset"]), (1, "lamp_state", 0.5, True))


if __name__ == "__main__":
    unittest.main()
