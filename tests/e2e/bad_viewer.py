#!/usr/bin/env python3
"""A misbehaving WebSocket viewer of iris-server, for the end-to-end tests (Python's standard library only).
  bad_viewer.py HOST PORT SIM stall SECONDS   subscribe, then never read again (a stalled client)
  bad_viewer.py HOST PORT SIM flap SECONDS    subscribe, read part of a frame, vanish; again and again
"""
import base64
import os
import random
import socket
import sys
import time


def subscribe(host, port, sim, receive_buffer=None):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    if receive_buffer:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
    s.connect((host, port))
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall((f"GET /ws?sim={sim} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
               f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
    reply = b""
    while b"\r\n\r\n" not in reply:
        chunk = s.recv(1)
        if not chunk:
            raise SystemExit("bad_viewer: the server closed the connection during the handshake")
        reply += chunk
    if b" 101 " not in reply.split(b"\r\n")[0]:
        raise SystemExit("bad_viewer: no WebSocket upgrade: " + reply.split(b"\r\n")[0].decode())
    return s


def main():
    host, port, sim, mode, seconds = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], float(sys.argv[5])
    deadline = time.time() + seconds
    if mode == "stall":
        s = subscribe(host, port, sim, receive_buffer=4096)
        print("bad_viewer: subscribed, reading nothing from now on", flush=True)
        while time.time() < deadline:
            time.sleep(0.1)
        s.close()
    elif mode == "flap":
        count = 0
        while time.time() < deadline:
            s = subscribe(host, port, sim)
            s.settimeout(2)
            try:
                s.recv(random.randint(1, 3000))
            except socket.timeout:
                pass
            s.close()
            count += 1
            print(f"bad_viewer: connection {count} opened and dropped", flush=True)
            time.sleep(0.05)  # a vanishing viewer, not a flood: the cores are the simulation's
    else:
        raise SystemExit("bad_viewer: mode must be stall or flap")


if __name__ == "__main__":
    main()
