#!/usr/bin/env python3
"""A WebSocket viewer of iris-server that waits for an Error message (Python's standard library only).
  watch_errors.py HOST PORT SIM PATTERN SECONDS
Subscribes to SIM, prints "subscribed", then reads every frame until a text message
{"type": "Error", "message": ...} whose message matches the regular expression PATTERN: prints it
and exits 0; exits 1 when SECONDS pass without one (the test's written cut-off).
"""
import json
import re
import socket
import sys
import time

from bad_viewer import subscribe


def frames(s):
    """Yields (opcode, payload) of the server's (unmasked) WebSocket frames."""
    buffer = b""

    def need(n):
        nonlocal buffer
        while len(buffer) < n:
            chunk = s.recv(65536)
            if not chunk:
                raise EOFError
            buffer += chunk
        out, buffer = buffer[:n], buffer[n:]
        return out

    while True:
        head = need(2)
        opcode, length = head[0] & 0x0F, head[1] & 0x7F
        if length == 126:
            length = int.from_bytes(need(2), "big")
        elif length == 127:
            length = int.from_bytes(need(8), "big")
        yield opcode, need(length)


def main():
    host, port, sim, pattern, seconds = sys.argv[1], int(sys.argv[2]), sys.argv[3], re.compile(sys.argv[4]), float(sys.argv[5])
    deadline = time.time() + seconds
    s = subscribe(host, port, sim)
    s.settimeout(1)
    print("watch_errors: subscribed", flush=True)
    try:
        for opcode, payload in frames(s):
            if time.time() > deadline:
                break
            if opcode != 1:
                continue
            message = json.loads(payload)
            if message.get("type") == "Error" and pattern.search(message.get("message", "")):
                print("watch_errors: " + message["message"], flush=True)
                return 0
    except (EOFError, socket.timeout):
        pass
    print(f"watch_errors: no Error matching {pattern.pattern!r} within {seconds:.0f} s", flush=True)
    return 1


if __name__ == "__main__":
    sys.exit(main())
