#!/usr/bin/env python3
"""Alternating upload benchmark: one server per binary; uploads of the same file alternate
between them, each waiting for its analysis job before the next upload (this machine changes
speed from minute to minute, so binaries are only compared round by round).

Usage: python3 scripts/bench-upload-ab.py FILE ROUNDS BIN [BIN ...]
  e.g. python3 scripts/bench-upload-ab.py target/bench/day24h-50hz.csv 6 /tmp/old target/release/rotometer
(`rotometer bench` writes target/bench/day24h-50hz.csv). Prints each upload (wall time, server
CPU, curl CPU) and per binary the median.

Every upload sends different bytes (a copy of FILE with one more sample line per upload, made
before the timing): a repeated file would take the duplicate path, whose staged copy is deleted
before the answer — on this machine's `discard`-mounted disk that unlink of 290 MB alone takes
~0.15 s."""
import json, os, re, subprocess, sys, tempfile, time, urllib.request, signal

_copies = 0
def unique_copy(src):
    """A copy of the canonical CSV `src` with `_copies` extra lines repeating its last sample
    at later times (50 Hz), so no two uploads have the same bytes."""
    global _copies
    _copies += 1
    dst = os.path.join(os.path.dirname(os.path.abspath(src)), "upload-ab.csv")
    if os.path.exists(dst):
        os.remove(dst)
    subprocess.run(["cp", src, dst], check=True)
    with open(src, "rb") as fh:
        fh.seek(-4096, os.SEEK_END)
        last = fh.read().rstrip(b"\n").split(b"\n")[-1].split(b",")
    t = float(last[0])
    with open(dst, "ab") as out:
        for k in range(1, _copies + 1):
            out.write(b",".join([f"{t + 0.02 * k:.3f}".encode()] + last[1:]) + b"\n")
    # The copy's own writeback (and the old copy's discard) must not overlap the timed upload.
    os.sync()
    time.sleep(1)
    return dst

def cpu_s(pid):
    with open(f"/proc/{pid}/stat") as f:
        parts = f.read().rsplit(")", 1)[1].split()
    return (int(parts[11]) + int(parts[12])) / os.sysconf("SC_CLK_TCK")

class Srv:
    def __init__(self, binary):
        target = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "target")
        os.makedirs(target, exist_ok=True)
        self.tmp = tempfile.mkdtemp(prefix="upb-", dir=target)
        data = os.path.join(self.tmp, "data")
        self.token = subprocess.run([binary, "token", "create", "--admin", "--data-dir", data], check=True,
                                    capture_output=True, text=True).stdout.strip().splitlines()[-1]
        self.p = subprocess.Popen([binary, "serve", "--bind", "127.0.0.1:0", "--data-dir", data],
                                  stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                                  env=dict(os.environ, RUST_LOG="warn", ROTOMETER_WEB_DIR="/nonexistent"))
        self.base = re.search(r"http://\S+", self.p.stdout.readline()).group(0)
        self.n = 0
    def req(self, m, path, body=None):
        r = urllib.request.Request(self.base + path, method=m, data=json.dumps(body).encode() if body else None,
                                   headers={"Authorization": f"Bearer {self.token}", "Content-Type": "application/json"})
        with urllib.request.urlopen(r) as resp:
            return json.loads(resp.read())
    def upload(self, f):
        f = unique_copy(f)
        self.n += 1
        sid = self.req("POST", "/api/v1/studies", {"name": f"s{self.n}"})["id"]
        pid = self.req("POST", f"/api/v1/studies/{sid}/participants", {"code": "P"})["id"]
        c0 = cpu_s(self.p.pid); k0 = os.times()
        t = time.time()
        out = subprocess.run(["curl", "-sS", "-T", f, "-H", f"Authorization: Bearer {self.token}",
                              f"{self.base}/api/v1/studies/{sid}/participants/{pid}/recordings?method=imu",
                              "-w", "\n%{http_code}"], check=True, capture_output=True, text=True).stdout
        dt = time.time() - t
        c1 = cpu_s(self.p.pid); k1 = os.times()
        body, code = out.rsplit("\n", 1)
        assert code == "201", out[:300]
        job = json.loads(body)["job"]["id"]
        while self.req("GET", f"/api/v1/jobs/{job}")["state"] in ("queued", "running"):
            time.sleep(0.2)
        return dt, c1 - c0, (k1.children_user - k0.children_user) + (k1.children_system - k0.children_system)

f, rounds, paths = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
srvs = [Srv(b) for b in paths]
bins = [f"{i}:{b}" for i, b in enumerate(paths)]  # the same binary may be given twice
res = {b: [] for b in bins}
try:
    for r in range(rounds):
        for b, s in zip(bins, srvs):
            res[b].append(s.upload(f))
            d = res[b][-1]
            print(f"round {r} {b}: {d[0]:.3f} s, server CPU {d[1]:.2f} s, curl {d[2]:.2f} s", flush=True)
finally:
    for s in srvs:
        s.p.send_signal(signal.SIGTERM); s.p.wait()
        subprocess.run(["rm", "-rf", s.tmp])
size = os.path.getsize(f)
for b in bins:
    w = sorted(x[0] for x in res[b]); c = sorted(x[1] for x in res[b])
    print(f"{b}: median {w[len(w)//2]:.3f} s = {size/1e6/w[len(w)//2]:.0f} MB/s (range {w[0]:.3f}-{w[-1]:.3f}), server CPU median {c[len(c)//2]:.2f} s")
