#!/usr/bin/env python3
"""Memory of checkoutd under two unauthenticated attacks of issue 13 (not a ctest).

Starts a checkoutd binary with the fake plugins in a fresh folder, then
  chunk-ext:    one connection sends a chunk extension without a line end
                (--mb megabytes, default 1024), as fast as the server reads it;
  method-label: --requests requests (default 20000) with invented 4 KB methods;
and prints the server's resident memory (VmRSS) before and after, and its peak
(VmHWM), from /proc/<pid>/status.

  tests/integration/attack_rss.py --binary build/bin/checkoutd --fakes build/tests/fakes
"""
import argparse
import json
import os
import re
import socket
import subprocess
import sys
import tempfile
import time


def status_mb(pid, key):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def start(binary, fakes, folder):
    cfg = {
        "ledger": os.path.join(folder, "ledger.db"),
        "artifacts_dir": os.path.join(folder, "artifacts"),
        "plugin_dirs": [fakes],
        "plugins": {"robot_driver": "fake_robot", "grasp_planner": "fake_planner", "barcode_reader": "fake_reader"},
        "tokens": [{"name": "pos-1", "role": "pos", "secret": "attack-pos-token-0123456789"}],
        "log_level": "error",
    }
    path = os.path.join(folder, "checkoutd.json")
    with open(path, "w") as f:
        json.dump(cfg, f)
    p = subprocess.Popen([binary, "--config", path, "--listen", "127.0.0.1:0"], stdout=subprocess.PIPE,
                         stderr=open(os.path.join(folder, "log"), "w"), text=True)
    line = p.stdout.readline()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if not m:
        p.kill()
        sys.exit(f"checkoutd did not start: {line!r}")
    return p, int(m.group(1))


def chunk_ext(port, mb):
    s = socket.create_connection(("127.0.0.1", port))
    s.settimeout(10)
    s.sendall(b"POST /v1/checkouts HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n1;ext=")
    block = b"a" * (1 << 20)
    sent = 0
    try:
        for _ in range(mb):
            s.sendall(block)
            sent += 1
    except OSError:
        pass
    s.close()
    return f"sent {sent} MB of chunk extension"


def method_label(port, n):
    s = socket.create_connection(("127.0.0.1", port))
    s.settimeout(10)
    f = s.makefile("rb")
    for i in range(n):
        s.sendall(b"X%d%s /v1/health HTTP/1.1\r\nHost: x\r\n\r\n" % (i, b"M" * 4000))
        length = 0
        while True:
            line = f.readline()
            if not line:
                return f"closed after {i} requests"
            if line.lower().startswith(b"content-length:"):
                length = int(line.split(b":")[1])
            if line in (b"\r\n", b"\n"):
                break
        f.read(length)
    s.close()
    m = socket.create_connection(("127.0.0.1", port))
    m.sendall(b"GET /metrics HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
    body = b""
    while chunk := m.recv(1 << 16):
        body += chunk
    return f"{n} invented methods; /metrics is {len(body) / 1e6:.2f} MB"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--fakes", required=True)
    ap.add_argument("--mb", type=int, default=1024)
    ap.add_argument("--requests", type=int, default=20000)
    a = ap.parse_args()
    for attack in ("chunk-ext", "method-label"):
        with tempfile.TemporaryDirectory() as folder:
            p, port = start(a.binary, a.fakes, folder)
            time.sleep(0.5)
            before = status_mb(p.pid, "VmRSS")
            t0 = time.time()
            what = chunk_ext(port, a.mb) if attack == "chunk-ext" else method_label(port, a.requests)
            dt = time.time() - t0
            time.sleep(0.5)
            after, peak = status_mb(p.pid, "VmRSS"), status_mb(p.pid, "VmHWM")
            print(f"{attack}: {what} in {dt:.1f} s; RSS {before:.0f} MB -> {after:.0f} MB, peak {peak:.0f} MB",
                  flush=True)
            p.terminate()
            p.wait(timeout=30)


if __name__ == "__main__":
    main()
