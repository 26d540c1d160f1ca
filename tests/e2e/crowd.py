#!/usr/bin/env python3
"""Clients of iris-server for the soak and fault tests (Python's standard library only, one process).

  crowd.py soak HOST PORT SIM TOKEN SECONDS SEED REPORT
      32 viewers and 2 steering clients that connect, read, stall and disconnect at random, 4 viewers
      that read all the time (their frames per second are reported: steady_fps), a client
      sending malformed messages, and an unauthorised one trying to steer, all for SECONDS. Checks
      what each saw and writes REPORT (JSON); exits 1 naming every violation.
  crowd.py watch HOST PORT SIM REPORT SECONDS [--linger S] [--token T]
      one well-behaved viewer until the server says Closed (or SECONDS pass), staying connected S
      seconds after Closed; REPORT: frames, steps, the longest gap, the Closed message.
  crowd.py vanish HOST PORT SIM COUNT
      COUNT times: request a PNG frame (allowed without the token), read part of it, then reset the
      connection (or close it) in the middle of the frame.
  crowd.py claim HOST SIM_PORT NAME SECRET_FILE
      introduce a simulation NAME on the simulation port (with the secret in SECRET_FILE); exit 0
      when the server accepts the name.
  crowd.py traces DIR RANKS
      the ranks' --insitu.trace files: all alike, and none holds a message of the unauthorised client.

The viewers' rules, which the checks hold them to: every frame is a well-formed Iris frame (u32
header length, JSON header, JPEG or PNG bytes of the stated length), steps never go back within a
session, and while a viewer reads, frames keep coming (no gap over the gap limit, below).

No check here bounds how fast anything is. The gap limit is relative: the larger of IRIS_SOAK_GAP
seconds (default 5) and GAP_STEPS of the simulation's steps, whose length is measured in the same
run from the frames themselves (the median of seconds per step between a viewer's consecutive
frames; a viewer that the server stalls misses frames, but the steps move on with the seconds, so a
stall does not move that median). A sanitizer or a loaded machine makes steps longer and the limit
with them; a viewer the server stalls (behind a stalled one, or a dead simulation) gets no frame
until a TCP timeout, minutes, far beyond either. Answers that must come (an Error to a malformed
message, the server's handshake reply) are waited for up to PATIENCE seconds: a cut-off for what
never comes, not a speed bound (what comes, comes in well under a second).
"""
import statistics
import asyncio
import base64
import json
import os
import random
import socket
import struct
import sys
import time

GAP_FLOOR = float(os.environ.get("IRIS_SOAK_GAP", "5"))  # seconds without a frame while reading, at least
GAP_STEPS = 4  # or this many of the simulation's steps, where they are longer (see above)
PATIENCE = 30  # seconds: how long an answer that must come is waited for
STEADY_VIEWERS = 4  # viewers that never stall: their frame rate is measured

# What the unauthorised client tries; no authorised client of the soak ever sends these values,
# so seeing one in the steering state (or in a rank's trace) means it got through.
MARK_BACKGROUND = [0.123, 0.456, 0.789]
MARK_WEIGHT = 0.777
MARK_ISO = 0.654
MARK_CAMERA = [1.23e-5, 1.23e-5, 1.23e-5]
INTRUDER_MESSAGES = [
    {"type": "BackgroundColor", "value": MARK_BACKGROUND},
    {"type": "SceneUpdate", "value": {"background": MARK_BACKGROUND}},
    {"type": "Weighting", "value": MARK_WEIGHT},
    {"type": "IsoSurfaceValue", "value": MARK_ISO},
    {"type": "CameraPosition", "value": MARK_CAMERA},
    {"type": "SimPause"},
    {"type": "CompositingModeMIP"},
    {"type": "PngWriterOn"},
    {"type": "Quality", "value": {"quality": 5, "adaptive": False}},
]
# Payloads as the simulation would receive them (f32 little-endian), for the ranks' traces.
INTRUDER_PAYLOADS = {
    "BackgroundColor": struct.pack("<3f", *MARK_BACKGROUND),
    "Weighting": struct.pack("<f", MARK_WEIGHT),
    "IsoSurfaceValue": struct.pack("<f", MARK_ISO),
    "CameraPosition": struct.pack("<3f", *MARK_CAMERA),
}
INTRUDER_ONLY_TYPES = ["SimPause", "CompositingModeMIP", "PngWriterOn"]


class Refused(Exception):
    def __init__(self, status, line):
        super().__init__(line)
        self.status = status


class Closed(Exception):
    pass


class WebSocket:
    """The client end of one WebSocket session (RFC 6455), unfragmented frames out, any in."""

    def __init__(self, reader, writer):
        self.reader, self.writer = reader, writer
        self.gate = asyncio.Event()  # cleared: stop reading (a stalled client)
        self.gate.set()

    @classmethod
    async def open(cls, host, port, sim, token=None, receive_buffer=None, target=None):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if receive_buffer:
            # Set before connecting, so that the window stays small: a stall then blocks the server's
            # write within a few kilobytes instead of after megabytes of kernel buffer.
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
        s.setblocking(False)
        try:
            await asyncio.get_running_loop().sock_connect(s, (host, port))
        except OSError:
            s.close()
            raise
        # A small limit makes asyncio stop reading from the socket after 2 x limit bytes buffered.
        reader, writer = await asyncio.open_connection(sock=s, limit=4096 if receive_buffer else 1 << 16)
        if target is None:
            target = f"/ws?sim={sim}" + (f"&token={token}" if token is not None else "")
        key = base64.b64encode(os.urandom(16)).decode()
        writer.write((f"GET {target} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
                      f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
        try:
            head = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), PATIENCE)
        except (asyncio.IncompleteReadError, asyncio.TimeoutError, asyncio.LimitOverrunError, OSError) as e:
            writer.close()
            raise Refused(0, f"no handshake reply ({type(e).__name__})")
        line = head.split(b"\r\n")[0].decode(errors="replace")
        parts = line.split()
        status = int(parts[1]) if len(parts) > 1 and parts[1].isdigit() else 0
        if status != 101:
            writer.close()
            raise Refused(status, line)
        return cls(reader, writer)

    @staticmethod
    def frame(opcode, payload, fin=True, mask=True, rsv=0, length=None):
        n = len(payload) if length is None else length
        head = bytes([(0x80 if fin else 0) | (rsv << 4) | opcode])
        m = 0x80 if mask else 0
        if n < 126:
            head += bytes([m | n])
        elif n < 65536:
            head += bytes([m | 126]) + struct.pack(">H", n)
        else:
            head += bytes([m | 127]) + struct.pack(">Q", n)
        if not mask:
            return head + payload
        key = os.urandom(4)
        body = bytes(b ^ key[i & 3] for i, b in enumerate(payload)) if len(payload) < 4096 else _mask_fast(payload, key)
        return head + key + body

    def send_text(self, text):
        self.writer.write(self.frame(0x1, text.encode() if isinstance(text, str) else text))

    def send_json(self, message):
        self.send_text(json.dumps(message))

    def send_raw(self, data):
        self.writer.write(data)

    async def receive(self):
        """(opcode, payload) of the next whole message; raises Closed at the end of the session."""
        data, first = b"", None
        while True:
            await self.gate.wait()
            try:
                b0, b1 = await self.reader.readexactly(2)
                n = b1 & 0x7F
                if n == 126:
                    (n,) = struct.unpack(">H", await self.reader.readexactly(2))
                elif n == 127:
                    (n,) = struct.unpack(">Q", await self.reader.readexactly(8))
                if b1 & 0x80:
                    raise Closed("the server masked a frame")
                payload = await self.reader.readexactly(n)
            except (asyncio.IncompleteReadError, ConnectionError, OSError) as e:
                raise Closed(type(e).__name__)
            opcode = b0 & 0x0F
            if opcode == 0x8:
                code = struct.unpack(">H", payload[:2])[0] if len(payload) >= 2 else 1005
                raise Closed(f"close {code} {payload[2:].decode(errors='replace')}")
            if opcode == 0x9:  # ping
                self.writer.write(self.frame(0xA, payload))
                continue
            if opcode == 0xA:
                continue
            if opcode != 0:
                first = opcode
            data += payload
            if b0 & 0x80:
                return first, data

    async def close(self, style="clean"):
        """clean: a WebSocket close; abrupt: the socket closed without one; reset: a TCP reset."""
        try:
            if style == "clean":
                self.writer.write(self.frame(0x8, struct.pack(">H", 1000)))
                await asyncio.wait_for(self.writer.drain(), 1)
            elif style == "reset":
                sock = self.writer.get_extra_info("socket")
                if sock is not None:
                    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        except (OSError, asyncio.TimeoutError, ConnectionError):
            pass
        self.writer.close()


def _mask_fast(payload, key):
    k = int.from_bytes(key * ((len(payload) + 3) // 4), "little")
    return (int.from_bytes(payload, "little") ^ k).to_bytes(len(payload) + 3 & ~3, "little")[: len(payload)]


def parse_frame(data):
    """The JSON header of one binary frame, after checking its form; raises ValueError."""
    if len(data) < 4:
        raise ValueError("frame shorter than its length field")
    (n,) = struct.unpack("<I", data[:4])
    if 4 + n > len(data):
        raise ValueError("header length beyond the frame")
    header = json.loads(data[4:4 + n])
    image = data[4 + n:]
    if header.get("bytes") != len(image):
        raise ValueError(f"header says {header.get('bytes')} bytes, frame holds {len(image)}")
    fmt = header.get("format")
    if not ((fmt == "jpeg" and image[:2] == b"\xff\xd8") or (fmt == "png" and image[:8] == b"\x89PNG\r\n\x1a\n")):
        raise ValueError(f"image bytes are not {fmt}")
    return header


class Observed:
    """What the well-behaved clients saw of the shared steering state."""

    def __init__(self):
        self.scene_states = 0
        self.backgrounds = set()
        self.marks = []  # (what, value) of any unauthorised value seen
        self.paused_seen = self.png_writer_seen = False
        self.closed = []

    def scene(self, value):
        self.scene_states += 1
        bg = value.get("background")
        if isinstance(bg, list) and len(bg) == 3:
            self.backgrounds.add(tuple(round(v, 3) for v in bg))
            if all(abs(a - b) < 1e-4 for a, b in zip(bg, MARK_BACKGROUND)):
                self.marks.append(("background", bg))
        if abs(value.get("weight_a", 0) - MARK_WEIGHT) < 1e-4:
            self.marks.append(("weight_a", value["weight_a"]))
        if abs(value.get("iso_value", 0) - MARK_ISO) < 1e-4:
            self.marks.append(("iso_value", value["iso_value"]))
        if value.get("mode") == "mip":
            self.marks.append(("mode", "mip"))
        pos = value.get("camera", {}).get("position")
        if isinstance(pos, list) and all(abs(a - b) < 1e-9 for a, b in zip(pos, MARK_CAMERA)):
            self.marks.append(("camera", pos))

    def state(self, value):
        if value.get("paused"):
            self.paused_seen = True
        if value.get("png_writer"):
            self.png_writer_seen = True


class Record:
    """One client's account: frames, the reading segments with their longest gaps, problems."""

    def __init__(self, name):
        self.name = name
        self.sessions = self.frames = self.connect_failures = 0
        self.segments = []  # [seconds, longest gap, frames] of every reading segment
        self.problems = []
        self.reading_since = None
        self.last_frame_at = None
        self.gap = 0.0
        self.segment_frames = 0
        self.last_step = None
        self.paces = []  # seconds per step between consecutive stream frames while reading
        self.last_stream = None  # (time, step) of the last stream frame while reading

    def begin_reading(self):
        self.reading_since = self.last_frame_at = time.monotonic()
        self.gap = 0.0
        self.segment_frames = 0
        self.last_stream = None

    def end_reading(self):
        if self.reading_since is None:
            return
        now = time.monotonic()
        self.gap = max(self.gap, now - self.last_frame_at)
        self.segments.append([round(now - self.reading_since, 2), round(self.gap, 2), self.segment_frames])
        self.reading_since = None

    def frame(self, data):
        try:
            header = parse_frame(data)
        except (ValueError, json.JSONDecodeError) as e:
            self.problems.append(f"bad frame: {e}")
            return None
        self.frames += 1
        now = time.monotonic()
        if self.reading_since is not None:
            self.gap = max(self.gap, now - self.last_frame_at)
            self.last_frame_at = now
            self.segment_frames += 1
        step = header.get("step", 0)
        if header.get("request", 0) == 0:  # a requested image may carry an older step
            if self.last_step is not None and step < self.last_step:
                self.problems.append(f"step went back from {self.last_step} to {step}")
            self.last_step = step
            if self.reading_since is not None:
                if self.last_stream is not None and step > self.last_stream[1]:
                    self.paces.append((now - self.last_stream[0]) / (step - self.last_stream[1]))
                self.last_stream = (now, step)
        return header

    def summary(self):
        return {"sessions": self.sessions, "frames": self.frames, "connect_failures": self.connect_failures,
                "segments": self.segments, "problems": self.problems}


def step_seconds(records):
    """The simulation's seconds per step as the viewers saw it (median), or None."""
    paces = [p for r in records for p in r.paces]
    return statistics.median(paces) if paces else None


def gap_limit(records):
    """Seconds a reading viewer may go without a frame: GAP_FLOOR, or GAP_STEPS steps if longer."""
    step = step_seconds(records)
    return max(GAP_FLOOR, GAP_STEPS * step) if step else GAP_FLOOR


def dispatch(record, observed, opcode, data, inbox=None):
    """Takes one message in: frames into the record, state into what was observed."""
    if opcode == 0x2:
        record.frame(data)
        return None
    try:
        message = json.loads(data)
    except json.JSONDecodeError:
        record.problems.append(f"text that is not JSON: {data[:80]!r}")
        return None
    kind = message.get("type")
    if observed is not None:
        if kind == "SceneState":
            observed.scene(message.get("value", {}))
        elif kind == "SimState":
            observed.state(message.get("value", {}))
        elif kind == "Closed":
            observed.closed.append(message.get("message"))
    if inbox is not None:
        inbox.put_nowait(message)
    return message


async def reader_loop(ws, record, observed, inbox=None):
    while True:
        opcode, data = await ws.receive()
        dispatch(record, observed, opcode, data, inbox)


async def steady_viewer(cfg, record, observed):
    """Watches without the token for the whole phase, never stalling: its frames per second are the
    frame rate an honest viewer gets (the soak with an attacker compares it with the run without)."""
    try:
        ws = await WebSocket.open(cfg["host"], cfg["port"], cfg["sim"])
    except (OSError, Refused) as e:
        record.problems.append(f"cannot connect: {e}")
        return
    record.sessions += 1
    record.begin_reading()
    start = time.monotonic()
    task = asyncio.create_task(reader_loop(ws, record, observed))
    done, _ = await asyncio.wait({task}, timeout=max(0.1, cfg["until"] - time.monotonic()))
    record.end_reading()
    record.fps = record.frames / max(0.1, time.monotonic() - start)
    if done and task.exception():
        record.problems.append(f"session ended by the server: {task.exception()}")
    task.cancel()
    await ws.close()


async def viewer(cfg, index, record, observed):
    """Watches without the token: reads for a while, stalls for a while, leaves in one of three ways."""
    rng = random.Random(cfg["seed"] * 1000 + index)
    small = index % 2 == 0  # half of them with a 4 KiB receive window, where a stall bites at once
    while time.monotonic() < cfg["until"]:
        try:
            ws = await WebSocket.open(cfg["host"], cfg["port"], cfg["sim"], receive_buffer=4096 if small else None)
        except (OSError, Refused) as e:
            record.connect_failures += 1
            if record.connect_failures > 50:
                record.problems.append(f"cannot connect: {e}")
                return
            await asyncio.sleep(0.5)
            continue
        record.sessions += 1
        task = asyncio.create_task(reader_loop(ws, record, observed))
        ended = None
        for _ in range(rng.randint(1, 4)):
            record.begin_reading()
            ws.gate.set()
            done, _ = await asyncio.wait({task}, timeout=min(rng.uniform(2, 10), max(0.1, cfg["until"] - time.monotonic())))
            record.end_reading()
            if done:
                ended = task.exception()
                break
            if time.monotonic() >= cfg["until"]:
                break
            if rng.random() < 0.5:  # a stall: stop reading, then come back (or leave)
                ws.gate.clear()
                await asyncio.sleep(min(rng.uniform(1, 6), max(0.0, cfg["until"] - time.monotonic())))
        if ended is not None:
            record.problems.append(f"session ended by the server: {ended}")
        task.cancel()
        await ws.close(rng.choice(["clean", "abrupt", "reset"]))
        await asyncio.sleep(rng.uniform(0.1, 1.5))


def steering_message(rng):
    """A steering message of the kind a person makes, never one of the unauthorised client's values.
    None of them changes what a frame costs to render (the camera, clipping and the opacity stay), so
    that the step rate with clients compares with the rate without: they cost what a change costs
    (a new table, a frame rendered again), as they would for a person."""
    kind = rng.random()
    if kind < 0.3:
        return {"type": "BackgroundColor", "value": [round(0.1 * rng.randint(0, 9), 1), 0.2, 0.3]}
    if kind < 0.45:
        return {"type": "Weighting", "value": round(0.2 * rng.randint(1, 5), 1)}
    if kind < 0.55:
        return {"type": "IsoSurfaceValue", "value": round(0.1 * rng.randint(2, 4), 1)}
    if kind < 0.62:
        return {"type": "Clipping", "value": [0, 0, 0, 1, 1, 1]}
    if kind < 0.7:
        return {"type": "CompositingModeAlphaBlend"}
    if kind < 0.8:
        return {"type": "TransferFunctionA", "value": [[0, 0, 0.2, 0.2], [1, rng.choice([0.5, 1.0]), 0, 0.2]]}
    if kind < 0.9:
        return {"type": "SceneUpdate", "value": {"background": [0.05, round(0.1 * rng.randint(0, 9), 1), 0.1]}}
    return {"type": "RequestDataSources"}


async def steerer(cfg, index, record, observed, steering):
    """Steers with the token at a person's pace, stalls at times, and reconnects at random."""
    rng = random.Random(cfg["seed"] * 1000 + 500 + index)
    while time.monotonic() < cfg["until"]:
        try:
            ws = await WebSocket.open(cfg["host"], cfg["port"], cfg["sim"], token=cfg["token"])
        except (OSError, Refused) as e:
            record.connect_failures += 1
            if record.connect_failures > 50:
                record.problems.append(f"cannot connect: {e}")
                return
            await asyncio.sleep(0.5)
            continue
        record.sessions += 1
        inbox = asyncio.Queue()
        task = asyncio.create_task(reader_loop(ws, record, observed, inbox))
        session_end = time.monotonic() + rng.uniform(5, 20)
        record.begin_reading()
        while time.monotonic() < min(session_end, cfg["until"]) and not task.done():
            message = steering_message(rng)
            ws.send_json(message)
            steering["sent"] += 1
            if rng.random() < 0.1 and ws.gate.is_set():  # stall for a while, still sending
                record.end_reading()
                ws.gate.clear()
            elif not ws.gate.is_set() and rng.random() < 0.5:
                ws.gate.set()
                record.begin_reading()
            await asyncio.sleep(min(rng.uniform(0.8, 2.5), max(0.0, cfg["until"] - time.monotonic())))
            while not inbox.empty():
                reply = inbox.get_nowait()
                if reply.get("type") == "Ack":
                    steering["acked"] += 1
                elif reply.get("type") == "Error" and not reply.get("message", "").startswith("simulation:"):
                    steering["errors"].append(reply.get("message"))
        if ws.gate.is_set():
            record.end_reading()
        ws.gate.set()
        # Replies still on their way count: read them for a moment before leaving.
        await asyncio.sleep(0.3)
        while not inbox.empty():
            reply = inbox.get_nowait()
            if reply.get("type") == "Ack":
                steering["acked"] += 1
        if task.done() and task.exception() and time.monotonic() < cfg["until"]:
            record.problems.append(f"session ended by the server: {task.exception()}")
        task.cancel()
        await ws.close(rng.choice(["clean", "abrupt", "reset"]))
        await asyncio.sleep(rng.uniform(0.2, 1.0))


async def expect(ws, inbox, task, want, seconds=PATIENCE):
    """Waits for an Error reply (want == "error") or for the server to end the session ("close")."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if want == "error":
            try:
                m = await asyncio.wait_for(inbox.get(), max(0.01, deadline - time.monotonic()))
            except asyncio.TimeoutError:
                break
            if m.get("type") == "Error":
                return True
        else:
            done, _ = await asyncio.wait({task}, timeout=max(0.01, deadline - time.monotonic()))
            if done:
                return True
    return False


def malformed_cases():
    """(name, how it is sent, what the server must do)."""
    big_table = [[0.5, 0.5, 0.5, 0.5]] * 5000
    text = [
        ("not JSON", "{{{", "error"),
        ("not an object", "[1, 2, 3]", "error"),
        ("type not a string", '{"type": 5}', "error"),
        ("unknown type", '{"type": "NoSuchMessage"}', "error"),
        ("unknown key", '{"type": "SimPlay", "extra": 1}', "error"),
        ("too few numbers", '{"type": "CameraPosition", "value": [1, 2]}', "error"),
        ("a string for a number", '{"type": "CameraPosition", "value": [1, 2, "x"]}', "error"),
        ("NaN", '{"type": "Weighting", "value": NaN}', "error"),
        ("overflow to infinity", '{"type": "Weighting", "value": 1e999}', "error"),
        ("beyond float", '{"type": "IsoSurfaceValue", "value": 1e300}', "error"),
        ("out of range", '{"type": "Weighting", "value": -3}', "error"),
        ("colour out of range", '{"type": "BackgroundColor", "value": [2, 0, 0]}', "error"),
        ("one-entry table", '{"type": "TransferFunctionA", "value": [[0, 0, 0, 0]]}', "error"),
        ("5000-entry table", json.dumps({"type": "TransferFunctionA", "value": big_table}), "error"),
        ("clip min over max", '{"type": "Clipping", "value": [1, 1, 1, 0, 0, 0]}', "error"),
        ("empty source A", '{"type": "DataSourceA", "value": ""}', "error"),
        ("scene with an unknown key", '{"type": "SceneUpdate", "value": {"no_such_key": 1}}', "error"),
        ("scene not an object", '{"type": "SceneUpdate", "value": "scene"}', "error"),
        ("zero image size", '{"type": "ImageSize", "value": [0, 0]}', "error"),
        ("huge image size", '{"type": "ImageSize", "value": [100000, 5]}', "error"),
        ("the server's StreamSettings", '{"type": "StreamSettings", "value": {"format": "jpeg", "quality": 5, "scale": 1}}', "error"),
        ("the simulation's VisName", '{"type": "VisName", "value": "hijack"}', "error"),
        ("the simulation's SceneState", '{"type": "SceneState", "value": {}}', "error"),
        ("CloseConnection", '{"type": "CloseConnection"}', "error"),
        ("quality 0", '{"type": "Quality", "value": {"quality": 0}}', "error"),
        ("image in GIF", '{"type": "RequestImage", "value": {"format": "gif"}}', "error"),
        ("deep nesting", '{"type": "SceneUpdate", "value": ' + "[" * 10000 + "]" * 10000 + "}", "error"),
    ]
    cases = [(name, ("text", body), want) for name, body, want in text]
    cases += [
        ("binary message", ("binary", b"\x00\x01\x02"), "error"),
        ("invalid UTF-8", ("raw", WebSocket.frame(0x1, b'{"type": "\xff\xfe"}')), "close"),
        ("unmasked frame", ("raw", WebSocket.frame(0x1, b'{"type": "SimPlay"}', mask=False)), "close"),
        ("reserved opcode", ("raw", WebSocket.frame(0x3, b"x")), "close"),
        ("reserved bits", ("raw", WebSocket.frame(0x1, b"{}", rsv=7)), "close"),
        ("continuation without a start", ("raw", WebSocket.frame(0x0, b"{}")), "close"),
        ("control frame over 125 bytes", ("raw", WebSocket.frame(0x9, b"p" * 200)), "close"),
        ("length of 2^62", ("raw", WebSocket.frame(0x1, b"", length=1 << 62)), "close"),
        ("text over 1 MiB", ("text", "x" * ((1 << 20) + 16)), "close"),
    ]
    return cases


async def sim_port_garbage(cfg, kind):
    """A broken simulation on the simulation port: the server answers Error (id 34), or closes."""
    reader, writer = await asyncio.open_connection(cfg["host"], cfg["sim_port"])
    if kind == "bytes":
        writer.write(os.urandom(64))
    elif kind == "huge length":
        writer.write(struct.pack("<II", 1, 0xFFFFFFFF))
    elif kind == "name in use":
        name = cfg["sim"].encode()
        writer.write(struct.pack("<II", 4, len(name)) + name)
    try:
        head = await asyncio.wait_for(reader.readexactly(8), PATIENCE)
        ok = struct.unpack("<II", head)[0] == 34
    except (asyncio.IncompleteReadError, asyncio.TimeoutError, ConnectionError):
        ok = kind != "name in use"  # closed at once is an answer too, except to a name hijack
    writer.close()
    return ok


async def malformed(cfg, record, report):
    """An authorised client whose every message is broken, plus broken HTTP and simulation peers."""
    rng = random.Random(cfg["seed"] * 1000 + 900)
    cases = malformed_cases()
    http_cases = [
        ("not HTTP", b"GARBAGE\r\n\r\n", (400,)),
        ("no such simulation", f"GET /ws?sim=no-such-sim HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         f"Sec-WebSocket-Key: {base64.b64encode(os.urandom(16)).decode()}\r\nSec-WebSocket-Version: 13\r\n\r\n".encode(), (404,)),
        ("headers over 64 KiB", b"GET /api/simulations HTTP/1.1\r\nX: " + b"a" * 70000 + b"\r\n\r\n", (400, 413, 431)),
        ("unknown path", b"GET /etc/passwd HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", (404,)),
        ("path escape", b"GET /../../../etc/passwd HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", (404, 400)),
        ("a foreign Host (DNS rebinding)", b"GET /api/simulations HTTP/1.1\r\nHost: rebound.example\r\n\r\n", (403,)),
    ]
    big_used = 0
    while time.monotonic() < cfg["until"]:
        pick = rng.random()
        if pick < 0.15:
            name, request, statuses = rng.choice(http_cases)
            try:
                reader, writer = await asyncio.open_connection(cfg["host"], cfg["port"])
                writer.write(request)
                line = await asyncio.wait_for(reader.readline(), PATIENCE)
                writer.close()
                parts = line.split()
                status = int(parts[1]) if len(parts) > 1 and parts[1].isdigit() else 0
                ok = status in statuses
            except (OSError, asyncio.TimeoutError, asyncio.IncompleteReadError) as e:
                ok, status = False, str(e)
            report["tried"] += 1
            if not ok:
                report["failures"].append(f"HTTP {name}: answered {status}")
            await asyncio.sleep(rng.uniform(0.2, 0.6))
            continue
        if pick < 0.25:
            kind = rng.choice(["bytes", "huge length", "name in use"])
            try:
                ok = await sim_port_garbage(cfg, kind)
            except OSError as e:
                ok = False
                kind += f" ({e})"
            report["tried"] += 1
            if not ok:
                report["failures"].append(f"simulation port, {kind}: no Error reply")
            await asyncio.sleep(rng.uniform(0.2, 0.6))
            continue
        try:
            ws = await WebSocket.open(cfg["host"], cfg["port"], cfg["sim"], token=cfg["token"])
        except (OSError, Refused) as e:
            report["failures"].append(f"cannot connect: {e}")
            await asyncio.sleep(0.5)
            continue
        inbox = asyncio.Queue()
        task = asyncio.create_task(reader_loop(ws, record, None, inbox))
        for _ in range(rng.randint(1, 8)):
            name, (how, body), want = rng.choice(cases)
            if name == "text over 1 MiB":
                if big_used >= 2:  # a megabyte from Python costs the cores; twice is enough
                    continue
                big_used += 1
            if how == "text":
                ws.send_text(body)
            elif how == "binary":
                ws.send_raw(WebSocket.frame(0x2, body))
            else:
                ws.send_raw(body)
            report["tried"] += 1
            if not await expect(ws, inbox, task, want):
                report["failures"].append(f"{name}: expected {want}")
            if task.done():
                break
            await asyncio.sleep(rng.uniform(0.1, 0.4))
        task.cancel()
        await ws.close(rng.choice(["clean", "abrupt", "reset"]))
        await asyncio.sleep(rng.uniform(0.1, 0.5))


async def intruder(cfg, record, report):
    """Tries to steer without the token, and with a wrong one."""
    rng = random.Random(cfg["seed"] * 1000 + 950)
    while time.monotonic() < cfg["until"]:
        if rng.random() < 0.3:
            token = rng.choice(["wrong", cfg["token"] + "x", cfg["token"][:-1], cfg["token"].upper() + "Z"])
            try:
                ws = await WebSocket.open(cfg["host"], cfg["port"], cfg["sim"], token=token)
                report["failures"].append(f"a wrong token ({token}) was let in")
                await ws.close()
            except Refused as e:
                if e.status == 403:
                    report["forbidden"] += 1
                else:
                    report["failures"].append(f"a wrong token was answered {e}, not 403")
            except OSError as e:
                report["failures"].append(f"cannot connect: {e}")
            await asyncio.sleep(rng.uniform(0.3, 1.0))
            continue
        try:
            ws = await WebSocket.open(cfg["host"], cfg["port"], cfg["sim"], token=rng.choice([None, ""]))
        except (OSError, Refused) as e:
            report["failures"].append(f"cannot connect as a watcher: {e}")
            await asyncio.sleep(0.5)
            continue
        inbox = asyncio.Queue()
        task = asyncio.create_task(reader_loop(ws, record, None, inbox))
        for _ in range(rng.randint(1, 6)):
            message = rng.choice(INTRUDER_MESSAGES)
            ws.send_json(message)
            report["tried"] += 1
            reply = None
            deadline = time.monotonic() + PATIENCE
            while time.monotonic() < deadline and reply is None:
                try:
                    m = await asyncio.wait_for(inbox.get(), deadline - time.monotonic())
                except asyncio.TimeoutError:
                    break
                if m.get("type") in ("Error", "Ack"):
                    reply = m
            if reply is None or reply.get("type") != "Error" or "token" not in reply.get("message", ""):
                report["failures"].append(f"{message['type']} without the token was answered {reply}")
            else:
                report["refused"] += 1
            await asyncio.sleep(rng.uniform(0.2, 0.8))
        task.cancel()
        await ws.close(rng.choice(["clean", "abrupt", "reset"]))


async def soak(host, port, sim, token, seconds, seed, report_path):
    sim_port = int(os.environ.get("IRIS_SIM_PORT", "0"))
    cfg = {"host": host, "port": port, "sim": sim, "token": token, "seed": seed, "sim_port": sim_port,
           "until": time.monotonic() + seconds}
    observed = Observed()
    viewers = [Record(f"viewer {i}") for i in range(32)]
    steady = [Record(f"steady viewer {i}") for i in range(STEADY_VIEWERS)]
    steerers = [Record(f"steerer {i}") for i in range(2)]
    steering = {"sent": 0, "acked": 0, "errors": []}
    bad = {"tried": 0, "failures": []}
    intrusion = {"tried": 0, "refused": 0, "forbidden": 0, "failures": []}
    tasks = [viewer(cfg, i, r, observed) for i, r in enumerate(viewers)]
    tasks += [steady_viewer(cfg, r, observed) for r in steady]
    tasks += [steerer(cfg, i, r, observed, steering) for i, r in enumerate(steerers)]
    if sim_port:
        tasks.append(malformed(cfg, Record("malformed"), bad))
    tasks.append(intruder(cfg, Record("intruder"), intrusion))
    # Every client stops at the deadline: whatever it was waiting for by then is cut short.
    running = [asyncio.ensure_future(t) for t in tasks]
    _, late = await asyncio.wait(running, timeout=seconds + 1)
    for t in late:
        t.cancel()
    await asyncio.wait(running)
    results = [t.exception() if not t.cancelled() else None for t in running]

    violations = []
    for r in results:
        if isinstance(r, BaseException):
            violations.append(f"a client failed: {type(r).__name__}: {r}")
    long_segments = 0
    limit = gap_limit(viewers + steady + steerers)
    step = step_seconds(viewers + steady + steerers)
    for r in viewers + steady + steerers:
        violations += [f"{r.name}: {p}" for p in r.problems]
        for length, gap, frames in r.segments:
            if length >= limit:
                long_segments += 1
                if gap > limit:
                    violations.append(f"{r.name}: no frame for {gap} s while reading (segment of {length} s, {frames} frames; "
                                      f"limit {limit:.1f} s, a step {step or 0:.3f} s)")
        if r.frames == 0:
            violations.append(f"{r.name}: received no frames at all")
    if long_segments == 0:
        violations.append("no viewer read for long enough to check that frames keep coming")
    if steering["sent"] == 0 or steering["acked"] < 0.8 * steering["sent"]:
        violations.append(f"steering: {steering['acked']} of {steering['sent']} messages acknowledged")
    violations += [f"steering refused: {e}" for e in steering["errors"]]
    if observed.scene_states == 0:
        violations.append("no viewer saw a SceneState: steering did not reach the simulation")
    violations += [f"malformed: {f}" for f in bad["failures"]]
    if sim_port and bad["tried"] == 0:
        violations.append("the malformed client sent nothing")
    violations += [f"unauthorised: {f}" for f in intrusion["failures"]]
    if intrusion["refused"] == 0:
        violations.append("the unauthorised client never got to try")
    violations += [f"unauthorised value in the steering state: {what} = {value}" for what, value in observed.marks]
    if observed.paused_seen:
        violations.append("the simulation was paused (only the unauthorised client sends SimPause)")
    if observed.png_writer_seen:
        violations.append("the PNG writer was switched on (only the unauthorised client sends PngWriterOn)")
    if observed.closed:
        violations.append(f"the server said Closed during the soak: {observed.closed[0]}")

    frames = sum(r.frames for r in viewers)
    steady_fps = sum(getattr(r, "fps", 0) for r in steady) / max(1, len(steady))
    report = {"seconds": seconds, "seed": seed, "viewer_frames": frames, "steady_fps": round(steady_fps, 2),
              "viewer_sessions": sum(r.sessions for r in viewers), "long_segments": long_segments,
              "longest_gap": max((g for r in viewers + steerers for length, g, _ in r.segments if length >= limit), default=0),
              "gap_limit": round(limit, 2), "step_seconds": round(step, 4) if step else None,
              "steering": steering, "scene_states": observed.scene_states,
              "backgrounds": sorted(observed.backgrounds), "malformed": bad, "unauthorised": intrusion,
              "viewers": {r.name: r.summary() for r in viewers + steady + steerers}, "violations": violations}
    with open(report_path, "w") as f:
        json.dump(report, f, indent=1)
    print(f"crowd: {seconds:.0f} s, {report['viewer_sessions']} viewer sessions, {frames} frames to viewers, "
          f"{steady_fps:.1f} frames/s to each steady viewer, "
          f"longest gap while reading {report['longest_gap']} s over {long_segments} segments (limit {limit:.1f} s, "
          f"a step {step or 0:.3f} s); steering "
          f"{steering['acked']}/{steering['sent']} acknowledged, {observed.scene_states} scene states seen; "
          f"{bad['tried']} malformed messages, {len(bad['failures'])} answered wrongly; unauthorised: "
          f"{intrusion['refused']} refused, {intrusion['forbidden']} wrong tokens forbidden", flush=True)
    for v in violations[:40]:
        print(f"crowd: VIOLATION: {v}", flush=True)
    return 1 if violations else 0


async def watch(host, port, sim, report_path, seconds, linger, token):
    record = Record("watcher")
    observed = Observed()
    ws = await WebSocket.open(host, port, sim, token=token)
    record.sessions = 1
    record.begin_reading()
    first_frame = None
    end = time.monotonic() + seconds
    closed_at = None
    reason = None
    steps = []
    while time.monotonic() < end:
        try:
            opcode, data = await asyncio.wait_for(ws.receive(), max(0.01, end - time.monotonic()))
        except asyncio.TimeoutError:
            break
        except Closed as e:
            reason = str(e)
            break
        message = dispatch(record, observed, opcode, data)
        if opcode == 0x2 and record.last_step is not None:
            steps.append(record.last_step)
            if first_frame is None:
                first_frame = time.monotonic()
                print("watch: first frame", flush=True)
        if message and message.get("type") == "Closed":
            closed_at = time.monotonic()
            print(f"watch: Closed: {message.get('message')}", flush=True)
            record.end_reading()
            await asyncio.sleep(linger)  # a browser tab left open on a finished run
            break
    if record.reading_since is not None:
        record.end_reading()
    await ws.close()
    report = {"frames": record.frames, "first_step": steps[0] if steps else None, "last_step": steps[-1] if steps else None,
              "closed": observed.closed, "ended": reason, "segments": record.segments, "problems": record.problems,
              "backgrounds": sorted(observed.backgrounds), "gap_limit": round(gap_limit([record]), 2),
              "step_seconds": round(step_seconds([record]) or 0, 3)}
    with open(report_path, "w") as f:
        json.dump(report, f, indent=1)
    return 0


async def vanish(host, port, sim, count):
    """Requests a PNG frame, and once it has begun to arrive, reads a random part of it and resets
    (or closes) the connection: the server is in the middle of writing it."""
    cut, sizes = 0, []
    for i in range(count):
        ws = await WebSocket.open(host, port, sim, receive_buffer=4096)
        ws.send_json({"type": "RequestImage", "value": {"format": "png"}})
        r = ws.reader
        deadline = time.monotonic() + PATIENCE

        async def take(n):
            return await asyncio.wait_for(r.readexactly(n), max(0.01, deadline - time.monotonic()))
        try:
            while True:
                b0, b1 = await take(2)
                n = b1 & 0x7F
                if n == 126:
                    (n,) = struct.unpack(">H", await take(2))
                elif n == 127:
                    (n,) = struct.unpack(">Q", await take(8))
                if b0 & 0x0F != 0x2:
                    await take(n)
                    continue
                (hn,) = struct.unpack("<I", await take(4))
                header = json.loads(await take(hn))
                rest = n - 4 - hn
                if header.get("request", 0) == 0:
                    await take(rest)  # a stream frame: not the one to vanish in
                    continue
                await take(random.randint(0, max(0, rest - 1)))
                sizes.append(n)
                cut += 1
                break
        except (asyncio.TimeoutError, asyncio.IncompleteReadError, ConnectionError) as e:
            print(f"vanish: connection {i}: no requested frame ({type(e).__name__})", flush=True)
        await ws.close("reset" if i % 2 == 0 else "abrupt")
        await asyncio.sleep(0.05)
    sizes.sort()
    print(f"vanish: {cut} of {count} connections dropped in the middle of a requested PNG frame of "
          f"{sizes[len(sizes) // 2] if sizes else 0} bytes (median)", flush=True)
    return 0 if cut >= count // 2 else 1


async def claim(host, sim_port, name, secret_file):
    reader, writer = await asyncio.open_connection(host, sim_port)
    with open(secret_file) as f:
        secret = f.read().strip().encode()
    authenticate = struct.pack("<Q", random.getrandbits(64)) + secret  # Authenticate: a run of its own, the secret
    writer.write(struct.pack("<II", 35, len(authenticate)) + authenticate)
    writer.write(struct.pack("<II", 4, len(name)) + name.encode())
    head = await asyncio.wait_for(reader.readexactly(8), PATIENCE)
    ident, length = struct.unpack("<II", head)
    body = await asyncio.wait_for(reader.readexactly(length), PATIENCE)
    writer.close()
    if ident == 34:
        print(f"claim: refused: {body.decode(errors='replace')}", flush=True)
        return 1
    print(f"claim: the name {name} was accepted (first reply id {ident})", flush=True)
    return 0


def fnv1a(data):
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def traces(folder, ranks):
    texts = []
    for r in range(ranks):
        with open(os.path.join(folder, f"insitu-trace-{r}.txt")) as f:
            texts.append(f.read())
    problems = [f"rank {r} applied other messages than rank 0" for r in range(1, ranks) if texts[r] != texts[0]]
    marked = {(name, str(len(p)), fnv1a(p)) for name, p in INTRUDER_PAYLOADS.items()}
    lines = texts[0].splitlines()
    for line in lines:
        parts = line.split()
        if len(parts) != 5:
            problems.append(f"a trace line of another form: {line}")
            continue
        _, name, size, digest, _ = parts
        if name in INTRUDER_ONLY_TYPES or (name, size, digest) in marked:
            problems.append(f"applied a message only the unauthorised client sends: {line}")
    print(f"traces: {len(lines)} messages applied, alike on {ranks} ranks" if not problems else "traces: " + "; ".join(problems[:10]))
    return 1 if problems else 0


def main():
    a = sys.argv[1:]
    if not a:
        raise SystemExit(__doc__)
    mode = a[0]
    if mode == "soak" and len(a) == 8:
        return asyncio.run(soak(a[1], int(a[2]), a[3], a[4], float(a[5]), int(a[6]), a[7]))
    if mode == "watch" and len(a) >= 6:
        linger = float(a[a.index("--linger") + 1]) if "--linger" in a else 0
        token = a[a.index("--token") + 1] if "--token" in a else None
        return asyncio.run(watch(a[1], int(a[2]), a[3], a[4], float(a[5]), linger, token))
    if mode == "vanish" and len(a) == 5:
        return asyncio.run(vanish(a[1], int(a[2]), a[3], int(a[4])))
    if mode == "claim" and len(a) == 5:
        return asyncio.run(claim(a[1], int(a[2]), a[3], a[4]))
    if mode == "traces" and len(a) == 3:
        return traces(a[1], int(a[2]))
    raise SystemExit(__doc__)


if __name__ == "__main__":
    sys.exit(main())
