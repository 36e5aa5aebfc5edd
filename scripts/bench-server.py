#!/usr/bin/env python3
"""Server benchmark (stdlib only): upload memory and speed for a 24-hour 50 Hz CSV, job time,
and cohort-summary latency over 200 participants x 7 recordings. Talks to 127.0.0.1 only.

Usage: scripts/bench-server.sh  (builds the release binary, then runs this)
       scripts/bench-server.py BINARY [--hours 24] [--participants 200] [--recordings 7]
"""
import argparse, json, math, os, re, shutil, signal, subprocess, sys, tempfile, time, urllib.request

def gen_csv(path, seconds, rate_hz, seed, yaw_dps=20.0):
    """A canonical CSV: standing, turning about z now and then; `seed` makes the bytes unique.
    Rows are assembled from precomputed pieces (Python formatting is the bottleneck)."""
    n = int(seconds * rate_hz)
    acc = [f",{j:.6f},{-j:.6f},{1 + j:.6f}," for j in (((k + seed) % 1000) * 1e-6 for k in range(1000))]
    gyr = {0: "0.0,0.0,0.000,20.0,0.0,-40.0\n", 1: f"0.0,0.0,{yaw_dps:.3f},20.0,0.0,-40.0\n",
           -1: f"0.0,0.0,{-yaw_dps:.3f},20.0,0.0,-40.0\n"}
    block = int(rate_hz * 9)
    with open(path, "w", buffering=1 << 20) as f:
        # The seed in a comment keeps every file's bytes distinct (the sample pattern repeats
        # for seeds 1000 apart, and the server deduplicates identical bytes).
        f.write(f"# device_id: BENCH-1\n# start_time: 2024-05-01T00:00:00Z\n# annotation.seed: {seed}\n")
        f.write("t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps,mag_x_ut,mag_y_ut,mag_z_ut\n")
        for start in range(0, n, 65536):
            rows = []
            for i in range(start, min(n, start + 65536)):
                b = i // block
                g = 1 if b % 7 == 0 else (-1 if b % 10 == 5 else 0)
                rows.append(f"{i / rate_hz:.3f}" + acc[i % 1000] + gyr[g])
            f.write("".join(rows))

class Api:
    def __init__(self, base, token):
        self.base, self.token = base, token
    def req(self, method, path, body=None, data=None, headers=None):
        h = {"Authorization": f"Bearer {self.token}"}
        if body is not None:
            data = json.dumps(body).encode(); h["Content-Type"] = "application/json"
        h.update(headers or {})
        r = urllib.request.Request(self.base + path, data=data, method=method, headers=h)
        try:
            with urllib.request.urlopen(r, timeout=600) as resp:
                return resp.status, json.loads(resp.read() or b"null")
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read() or b"null")
    def upload_file(self, path, file_path):
        size = os.path.getsize(file_path)
        with open(file_path, "rb") as f:
            r = urllib.request.Request(self.base + path, data=f, method="PUT",
                                       headers={"Authorization": f"Bearer {self.token}", "Content-Length": str(size)})
            with urllib.request.urlopen(r, timeout=3600) as resp:
                return resp.status, json.loads(resp.read())

def rss_kib(pid, key):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return -1

def cpu_s(pid):
    """User + system CPU seconds of process `pid` so far (all its threads)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

def wait_job(api, job, timeout=3600):
    t0 = time.time()
    while True:
        s, j = api.req("GET", f"/api/v1/jobs/{job}")
        if j["state"] not in ("queued", "running"):
            return j
        if time.time() - t0 > timeout:
            raise SystemExit(f"job {job} still {j['state']}")
        time.sleep(0.05)

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--participants", type=int, default=200)
    ap.add_argument("--recordings", type=int, default=7)
    ap.add_argument("--queries", type=int, default=300)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="rotometer-bench-")
    data = os.path.join(tmp, "data")
    token = subprocess.run([a.binary, "token", "create", "--admin", "--data-dir", data],
                           check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1]
    srv = subprocess.Popen([a.binary, "serve", "--bind", "127.0.0.1:0", "--data-dir", data],
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                           env=dict(os.environ, RUST_LOG="warn", ROTOMETER_WEB_DIR=os.path.join(tmp, "none")))
    try:
        line = srv.stdout.readline()
        base = re.search(r"http://\S+", line).group(0)
        api = Api(base, token)
        s, study = api.req("POST", "/api/v1/studies", {"name": "bench"})
        sid = study["id"]
        s, cohort = api.req("POST", f"/api/v1/studies/{sid}/cohorts", {"name": "all"})
        s, p0 = api.req("POST", f"/api/v1/studies/{sid}/participants", {"code": "BIG", "cohort_id": cohort["id"]})

        big = os.path.join(tmp, "day.csv")
        t = time.time(); gen_csv(big, a.hours * 3600, 50.0, 1); gen_s = time.time() - t
        size = os.path.getsize(big)
        # Disk-speed reference: what the upload has to do at least — read the file, write a copy
        # in the data directory's file system, hash it (SHA-256), fsync — in one process. Taken
        # before the upload and again after its job (this machine's disk and CPU speed drift
        # over minutes), and the upload compared with their mean.
        # The second reference ("overlapped") also syncs every 16 MiB on a second thread while
        # it copies, as the server's staging writer does: the fairer bar for an upload that
        # overlaps the disk's writeback with the transfer. The third ("disk alone") is the
        # overlapped copy without the hash: the disk's own speed, which an upload that hashes on
        # another core could in principle reach.
        import hashlib, threading
        def disk_reference(overlap=False, hash=True):
            t = time.time()
            h = hashlib.sha256()
            with open(big, "rb") as src, open(os.path.join(tmp, "copy.tmp"), "wb", buffering=0) as dst:
                syncer, since = None, 0
                while chunk := src.read(1 << 20):
                    if hash:
                        h.update(chunk)
                    dst.write(chunk); since += len(chunk)
                    if overlap and since >= 16 << 20 and (syncer is None or not syncer.is_alive()):
                        syncer = threading.Thread(target=os.fdatasync, args=(dst.fileno(),)); syncer.start(); since = 0
                if syncer: syncer.join()
                os.fsync(dst.fileno())
            os.remove(os.path.join(tmp, "copy.tmp"))
            return time.time() - t
        copy_s, over_s, raw_s = disk_reference(), disk_reference(overlap=True), disk_reference(overlap=True, hash=False)
        base_rss = rss_kib(srv.pid, "VmRSS")
        cpu0, kids0 = cpu_s(srv.pid), os.times()
        # BENCH_PERF=FILE: record a `perf` profile of the server during the upload only.
        perf = None
        if os.environ.get("BENCH_PERF"):
            perf = subprocess.Popen(["perf", "record", "-e", "cpu-clock", "-F", "2000", "-g", "-p", str(srv.pid),
                                     "-o", os.environ["BENCH_PERF"]], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(0.5)
        t = time.time()
        # curl streams the file from disk (Python's http.client would be the bottleneck).
        out = subprocess.run(["curl", "-sS", "-T", big, "-H", f"Authorization: Bearer {token}",
                              f"{base}/api/v1/studies/{sid}/participants/{p0['id']}/recordings?method=imu",
                              "-w", "\n%{http_code}"], check=True, capture_output=True, text=True).stdout
        up_s = time.time() - t
        if perf:
            perf.send_signal(signal.SIGINT); perf.wait()
        # CPU used during the upload: the server's (all threads) and curl's.
        srv_cpu = cpu_s(srv.pid) - cpu0
        kids1 = os.times()
        curl_cpu = (kids1.children_user - kids0.children_user) + (kids1.children_system - kids0.children_system)
        body, code = out.rsplit("\n", 1)
        s, up = int(code), json.loads(body)
        assert s == 201, (s, up)
        upload_peak = rss_kib(srv.pid, "VmHWM")
        t = time.time(); j = wait_job(api, up["job"]["id"]); job_s = time.time() - t
        assert j["state"] == "succeeded", j
        job_peak = rss_kib(srv.pid, "VmHWM")
        copy2_s, over2_s, raw2_s = disk_reference(), disk_reference(overlap=True), disk_reference(overlap=True, hash=False)
        t = time.time()
        off = subprocess.run([a.binary, "analyze", "--json", "--method", "imu", big], capture_output=True)
        offline_s = time.time() - t
        print(f"upload: {size/1e6:.0f} MB ({a.hours:g} h at 50 Hz) in {up_s:.2f} s = {size/1e6/up_s:.0f} MB/s "
              f"(includes the full-file check); server RSS before {base_rss/1024:.0f} MiB, peak during upload {upload_peak/1024:.0f} MiB")
        print(f"upload CPU: server {srv_cpu:.2f} s, curl {curl_cpu:.2f} s in {up_s:.2f} s of wall time on {os.cpu_count()} cores")
        print(f"disk reference: read + copy + SHA-256 + fsync of the same file in {copy_s:.2f} s = {size/1e6/copy_s:.0f} MB/s "
              f"before the upload, {copy2_s:.2f} s = {size/1e6/copy2_s:.0f} MB/s after its job; "
              f"upload at {100 * (copy_s + copy2_s) / 2 / up_s:.0f} % of their mean speed")
        print(f"disk reference, overlapped (fdatasync every 16 MiB on a second thread): {over_s:.2f} s = "
              f"{size/1e6/over_s:.0f} MB/s before, {over2_s:.2f} s = {size/1e6/over2_s:.0f} MB/s after; "
              f"upload at {100 * (over_s + over2_s) / 2 / up_s:.0f} % of their mean speed")
        print(f"disk alone (the overlapped copy without SHA-256): {raw_s:.2f} s = {size/1e6/raw_s:.0f} MB/s before, "
              f"{raw2_s:.2f} s = {size/1e6/raw2_s:.0f} MB/s after; upload at {100 * (raw_s + raw2_s) / 2 / up_s:.0f} % of their mean speed")
        print(f"job: {job_s:.2f} s after the upload answered (offline analyze of the same file: {offline_s:.2f} s); "
              f"server peak RSS including the job {job_peak/1024:.0f} MiB; (file generation {gen_s:.0f} s)")
        os.remove(big)

        # 200 participants x 7 recordings, small files, then the cohort summary latency.
        small = os.path.join(tmp, "small.csv")
        jobs = []
        t = time.time()
        for pi in range(a.participants):
            s, p = api.req("POST", f"/api/v1/studies/{sid}/participants", {"code": f"P{pi:04d}", "cohort_id": cohort["id"]})
            for r in range(a.recordings):
                gen_csv(small, 60.0, 50.0, 10_000 + pi * 100 + r, yaw_dps=20.0 + (pi % 5))
                s, up = api.upload_file(f"/api/v1/studies/{sid}/participants/{p['id']}/recordings?method=imu", small)
                assert s == 201, (s, up)
                jobs.append(up["job"]["id"])
        for jid in jobs:
            assert wait_job(api, jid)["state"] == "succeeded"
        fill_s = time.time() - t
        lat = []
        for _ in range(a.queries):
            t = time.perf_counter()
            s, cs = api.req("GET", f"/api/v1/studies/{sid}/cohorts/{cohort['id']}/summary")
            lat.append((time.perf_counter() - t) * 1000)
            assert s == 200 and cs["participants"] == a.participants + 1, (s, cs.get("participants"))
        lat.sort()
        p = lambda q: lat[min(len(lat) - 1, math.ceil(q * len(lat)) - 1)]
        print(f"cohort summary over {a.participants + 1} participants x {a.recordings} recordings "
              f"({len(jobs) + 1} results; filled in {fill_s:.0f} s): {a.queries} requests, "
              f"p50 {p(0.50):.1f} ms, p99 {p(0.99):.1f} ms, max {lat[-1]:.1f} ms")
    finally:
        srv.terminate(); srv.wait(timeout=60)
        # The data directory holds the stored recordings (~565 MB a run): never leave it.
        shutil.rmtree(tmp, ignore_errors=True)

if __name__ == "__main__":
    main()
