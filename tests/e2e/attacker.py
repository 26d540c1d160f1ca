#!/usr/bin/env python3
"""An attacker on the same host as iris-server, for the attack and soak tests (Python's standard library
only, one process, every loop bounded in count and time, loopback only).

  attacker.py all HOST HTTP_PORT SIM_PORT INFO_PORT SIM SECONDS REPORT [--rate R]
      everything below at once, paced (R new connections a second in all, default 100), for SECONDS;
      INFO_PORT 0 when the server has no UDP list. Checks what the server answered each attack and
      writes REPORT (JSON); exits 1 naming every violation.
  attacker.py introductions HOST SIM_PORT COUNT NAME
      COUNT fake introductions (VisName without the secret, a wrong secret, the name NAME of the
      honest run) from many loopback addresses; none may be accepted.
  attacker.py hold HOST HTTP_PORT SIM COUNT SECONDS
      COUNT idle connections, half-sent requests and watchers that answer pings from one address,
      held (and reopened when closed) for SECONDS; prints how many the server kept at most.
  attacker.py flood HOST PORT COUNT SECONDS
      COUNT connections opened and held for SECONDS, nothing sent (to run a server out of descriptors).

The attacks, one coroutine each: fake introductions on the simulation port (no secret, a wrong one,
squatting the honest run's name, a header claiming a huge payload), from addresses 127.0.6.x; from one
address (127.0.5.1) idle HTTP connections, half-sent requests trickling a byte at a time, WebSocket
watchers that answer every ping, a watcher asking for images as fast as it is answered; requests
naming a foreign Host (DNS rebinding) and upgrades from a foreign Origin; UDP datagrams that begin
with the list query but go on, and the query itself as fast as the pacing allows.
"""
import asyncio
import base64
import json
import os
import random
import socket
import struct
import sys
import time

ATTACKER = "127.0.5.1"  # one peer of the HTTP port
ERROR_ID, STREAM_SETTINGS_ID = 34, 32


class Pace:
    """At most `rate` new connections a second over all the attacks (a bounded attacker: what is
    measured is what the server lets it do, not how many cores it has)."""

    def __init__(self, rate):
        self.interval, self.next = 1.0 / rate, time.monotonic()

    async def wait(self):
        now = time.monotonic()
        self.next = max(self.next + self.interval, now)
        if self.next > now:
            await asyncio.sleep(self.next - now)


async def connect(host, port, source=None, timeout=3):
    return await asyncio.wait_for(
        asyncio.open_connection(host, port, local_addr=(source, 0) if source else None), timeout)


def close(writer, reset=False):
    try:
        if reset:
            sock = writer.get_extra_info("socket")
            if sock is not None:
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        writer.close()
    except OSError:
        pass


async def first_reply(reader, timeout=5):
    """The id of the first framed message the simulation port sends back, or None if it closed."""
    try:
        head = await asyncio.wait_for(reader.readexactly(8), timeout)
        return struct.unpack("<II", head)[0]
    except (asyncio.IncompleteReadError, ConnectionError, OSError):
        return None


def frame(ident, payload=b""):
    return struct.pack("<II", ident, len(payload)) + payload


async def fake_introduction(host, sim_port, kind, name, source):
    """One fake simulation; True when the server refused it (Error, or closed) as it must."""
    reader, writer = await connect(host, sim_port, source)
    try:
        if kind == "no secret":
            writer.write(frame(4, name.encode()))
        elif kind == "wrong secret":
            writer.write(frame(35, struct.pack("<Q", 1) + b"guessed-" + os.urandom(4).hex().encode()) + frame(4, name.encode()))
        elif kind == "huge":
            writer.write(struct.pack("<II", 1, 60 << 20))  # an Image header claiming 60 MiB
        elif kind == "silent":
            await asyncio.sleep(0.5)
        reply = await first_reply(reader, 12)
        return reply in (ERROR_ID, None)  # never StreamSettings (accepted)
    finally:
        close(writer, reset=random.random() < 0.5)


async def introductions(host, sim_port, count, name, pace=None, until=None, report=None):
    kinds = ["no secret", "wrong secret", "huge", "no secret", "wrong secret"]
    accepted = refused = errors = 0
    for i in range(count):
        if until and time.monotonic() > until:
            break
        if pace:
            await pace.wait()
        source = f"127.0.6.{1 + i % 200}"
        target = name if i % 3 == 0 else f"fake-{i}"
        try:
            ok = await fake_introduction(host, sim_port, kinds[i % len(kinds)], target, source)
        except (OSError, asyncio.TimeoutError):
            errors += 1
            continue
        if ok:
            refused += 1
        else:
            accepted += 1
    if report is not None:
        report.update({"introductions_refused": refused, "introductions_accepted": accepted, "introduction_errors": errors})
    return accepted, refused, errors


def upgrade_request(sim, host_header, origin=None, token=None):
    key = base64.b64encode(os.urandom(16)).decode()
    target = f"/ws?sim={sim}" + (f"&token={token}" if token else "")
    return (f"GET {target} HTTP/1.1\r\nHost: {host_header}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            + (f"Origin: {origin}\r\n" if origin else "")
            + f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode()


async def status_line(reader, timeout=5):
    try:
        line = await asyncio.wait_for(reader.readline(), timeout)
    except (asyncio.TimeoutError, ConnectionError, OSError, asyncio.IncompleteReadError):
        return 0
    parts = line.split()
    return int(parts[1]) if len(parts) > 1 and parts[1].isdigit() else 0


class Holder:
    """Idle connections, half-sent requests and ping-answering watchers from one address, reopened
    when the server closes them, up to `count` at once; counts how many stay open."""

    def __init__(self, host, port, sim, count, until, pace):
        self.host, self.port, self.sim, self.count, self.until, self.pace = host, port, sim, count, until, pace
        self.open = 0
        self.most = 0
        self.opened = 0
        self.watchers = 0
        self.samples = []

    async def one(self, index):
        kind = ("idle", "trickle", "watcher")[index % 3]
        while time.monotonic() < self.until:
            await self.pace.wait()
            try:
                reader, writer = await connect(self.host, self.port, ATTACKER)
            except (OSError, asyncio.TimeoutError):
                await asyncio.sleep(0.5)
                continue
            self.opened += 1
            self.open += 1
            try:
                if kind == "idle":
                    await asyncio.wait_for(reader.read(1), max(0.01, self.until - time.monotonic()))
                elif kind == "trickle":  # a request, a byte every second
                    for byte in b"GET /api/simulations HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + b"a" * 1000:
                        writer.write(bytes([byte]))
                        try:
                            if not await asyncio.wait_for(reader.read(1), 1):
                                break  # the server closed it
                        except asyncio.TimeoutError:
                            pass
                        if time.monotonic() > self.until:
                            break
                else:
                    writer.write(upgrade_request(self.sim, f"127.0.0.1:{self.port}"))
                    if await status_line(reader) == 101:
                        self.watchers += 1
                        await reader.readuntil(b"\r\n\r\n")
                        while time.monotonic() < self.until:  # answer pings, read nothing else worth reading
                            b0, b1 = await asyncio.wait_for(reader.readexactly(2), max(0.01, self.until - time.monotonic()))
                            n = b1 & 0x7F
                            if n == 126:
                                (n,) = struct.unpack(">H", await reader.readexactly(2))
                            elif n == 127:
                                (n,) = struct.unpack(">Q", await reader.readexactly(8))
                            payload = await reader.readexactly(n)
                            if b0 & 0x0F == 0x9:
                                key = os.urandom(4)
                                writer.write(bytes([0x8A, 0x80 | len(payload)]) + key + bytes(b ^ key[i & 3] for i, b in enumerate(payload)))
                            elif b0 & 0x0F == 0x8:
                                break
            except (asyncio.TimeoutError, asyncio.IncompleteReadError, ConnectionError, OSError, asyncio.LimitOverrunError):
                pass
            finally:
                self.open -= 1
                close(writer)

    async def sample(self):
        while time.monotonic() < self.until:
            self.most = max(self.most, self.open)
            self.samples.append(self.open)
            await asyncio.sleep(0.25)

    async def run(self):
        await asyncio.gather(self.sample(), *(self.one(i) for i in range(self.count)))


async def image_requests(host, port, sim, until, report):
    """A watcher asking for an image as soon as the last one is answered (a paused run renders each)."""
    acked = refused = 0
    while time.monotonic() < until:
        try:
            reader, writer = await connect(host, port, ATTACKER)
        except (OSError, asyncio.TimeoutError):
            await asyncio.sleep(1)
            continue
        writer.write(upgrade_request(sim, f"127.0.0.1:{port}"))
        if await status_line(reader) != 101:
            close(writer)
            await asyncio.sleep(1)
            continue
        try:
            await reader.readuntil(b"\r\n\r\n")
            text = json.dumps({"type": "RequestImage", "value": {"format": "png"}}).encode()
            key = os.urandom(4)
            message = bytes([0x81, 0x80 | len(text)]) + key + bytes(b ^ key[i & 3] for i, b in enumerate(text))
            writer.write(message)
            while time.monotonic() < until:
                b0, b1 = await asyncio.wait_for(reader.readexactly(2), 10)
                n = b1 & 0x7F
                if n == 126:
                    (n,) = struct.unpack(">H", await reader.readexactly(2))
                elif n == 127:
                    (n,) = struct.unpack(">Q", await reader.readexactly(8))
                payload = await reader.readexactly(n)
                if b0 & 0x0F == 0x1:
                    m = json.loads(payload)
                    if m.get("type") == "Ack":
                        acked += 1
                    elif m.get("type") == "Error":
                        refused += 1
                        writer.write(message)  # at once again
                elif b0 & 0x0F == 0x2:
                    (hn,) = struct.unpack("<I", payload[:4])
                    if json.loads(payload[4:4 + hn]).get("request", 0):
                        writer.write(message)
                elif b0 & 0x0F == 0x9:
                    key = os.urandom(4)
                    writer.write(bytes([0x8A, 0x80 | len(payload)]) + key + bytes(b ^ key[i & 3] for i, b in enumerate(payload)))
        except (asyncio.TimeoutError, asyncio.IncompleteReadError, ConnectionError, OSError, asyncio.LimitOverrunError, ValueError):
            pass
        finally:
            close(writer)
    report.update({"image_requests_acked": acked, "image_requests_refused": refused})


async def foreign_pages(host, port, sim, until, pace, report):
    """Requests that name another host (a rebound DNS name) and upgrades from another site's page."""
    tried = wrong = unanswered = 0
    while time.monotonic() < until:
        await pace.wait()
        await asyncio.sleep(0.05)
        try:
            reader, writer = await connect(host, port, ATTACKER)
        except (OSError, asyncio.TimeoutError):
            continue
        if tried % 2:
            writer.write(f"GET /api/simulations HTTP/1.1\r\nHost: rebound.attacker.example:{port}\r\nConnection: close\r\n\r\n".encode())
        else:
            writer.write(upgrade_request(sim, f"127.0.0.1:{port}", origin="http://attacker.example"))
        status = await status_line(reader)
        close(writer)
        tried += 1
        # An answer must be the refusal (403, or 503 when this address is over its limits). No
        # answer at all (the server closed a connection over this address's limit, or a loaded
        # machine took longer than the read's timeout) serves nothing: counted apart.
        if status == 0:
            unanswered += 1
        elif status not in (403, 503):
            wrong += 1
    report.update({"foreign_tried": tried, "foreign_answered_wrongly": wrong, "foreign_unanswered": unanswered})


async def udp(host, info_port, until, report):
    """The query, and datagrams that begin with it but go on; replies counted and measured."""
    if not info_port:
        return
    loop = asyncio.get_running_loop()
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setblocking(False)
    s.bind((ATTACKER, 0))
    query = struct.pack("<II", 19, 0)
    sent = sent_bytes = exact = replies = reply_bytes = 0
    while time.monotonic() < until:
        for _ in range(10):
            data = query if random.random() < 0.5 else query + os.urandom(500)
            s.sendto(data, (host, info_port))
            sent += 1
            exact += data == query
            sent_bytes += len(data)
        await asyncio.sleep(0.1)
        while True:
            try:
                data = s.recv(65536)
            except BlockingIOError:
                break
            replies += 1
            reply_bytes += len(data)
    s.close()
    report.update({"udp_sent": sent, "udp_exact_queries": exact, "udp_sent_bytes": sent_bytes, "udp_replies": replies,
                   "udp_reply_bytes": reply_bytes})


async def attack_all(host, http_port, sim_port, info_port, sim, seconds, report_path, rate):
    until = time.monotonic() + seconds
    pace = Pace(rate)
    report = {"seconds": seconds}
    holder = Holder(host, http_port, sim, 150, until, pace)
    intro = {}
    await asyncio.gather(
        holder.run(),
        introductions(host, sim_port, 1 << 30, sim, pace, until, intro),
        image_requests(host, http_port, sim, until, report),
        foreign_pages(host, http_port, sim, until, pace, report),
        udp(host, info_port, until, report))
    report.update(intro)
    report.update({"held_most": holder.most, "held_opened": holder.opened, "watchers_admitted": holder.watchers})
    violations = []
    if intro.get("introductions_accepted"):
        violations.append(f"{intro['introductions_accepted']} fake introductions were accepted")
    if report.get("foreign_answered_wrongly"):
        violations.append(f"{report['foreign_answered_wrongly']} foreign Host/Origin requests were served")
    if info_port and report.get("udp_replies", 0) > report.get("udp_exact_queries", 0):
        violations.append("the UDP port answered datagrams that were not the exact query")
    if info_port and report.get("udp_reply_bytes", 0) > 10 * report.get("udp_sent_bytes", 1):
        violations.append("the UDP port sent more than ten times the bytes it was sent")
    report["violations"] = violations
    with open(report_path, "w") as f:
        json.dump(report, f, indent=1)
    print("attacker: " + ", ".join(f"{k} {v}" for k, v in report.items() if k != "violations"), flush=True)
    for v in violations:
        print(f"attacker: VIOLATION: {v}", flush=True)
    return 1 if violations else 0


async def hold(host, port, sim, count, seconds):
    until = time.monotonic() + seconds
    holder = Holder(host, port, sim, count, until, Pace(500))
    await holder.run()
    print(f"hold: {holder.opened} connections opened from {ATTACKER}, at most {holder.most} open at once, "
          f"{holder.watchers} watcher sessions admitted", flush=True)
    return 0


def flood(host, port, count, seconds):
    held = []
    for _ in range(count):
        s = socket.socket()
        s.setblocking(False)
        try:
            s.connect((host, port))
        except BlockingIOError:
            pass
        except OSError:
            s.close()
            continue
        held.append(s)
    print(f"flood: {len(held)} connections opened", flush=True)
    time.sleep(seconds)
    for s in held:
        s.close()
    return 0


def main():
    a = sys.argv[1:]
    if a and a[0] == "all" and len(a) >= 8:
        rate = float(a[a.index("--rate") + 1]) if "--rate" in a else 100.0
        return asyncio.run(attack_all(a[1], int(a[2]), int(a[3]), int(a[4]), a[5], float(a[6]), a[7], rate))
    if a and a[0] == "introductions" and len(a) == 5:
        accepted, refused, errors = asyncio.run(introductions(a[1], int(a[2]), int(a[3]), a[4]))
        print(f"introductions: {refused} refused, {accepted} accepted, {errors} could not connect", flush=True)
        return 1 if accepted else 0
    if a and a[0] == "hold" and len(a) == 6:
        return asyncio.run(hold(a[1], int(a[2]), a[3], int(a[4]), float(a[5])))
    if a and a[0] == "flood" and len(a) == 5:
        return flood(a[1], int(a[2]), int(a[3]), float(a[4]))
    raise SystemExit(__doc__)


if __name__ == "__main__":
    sys.exit(main())
