//! End-to-end test support: build and start the real `rotometer` binary on a free port with a
//! temporary data directory, and speak HTTP to it.
//!
//! Finding the binary: `CARGO_BIN_EXE_*` exists only for a package's own integration tests, so
//! this crate builds `rotometer` with `escargot` (which runs `cargo build -p rotometer-server
//! --bin rotometer` in the same profile as the tests, in the workspace's target directory, and
//! reports the executable's path from cargo's JSON messages). That works from a fresh clone and
//! never picks up a stale binary; after the first build it is a no-op. `ROTOMETER_BIN` overrides.

pub mod openapi_check;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// How long a server may take to start listening.
pub const START_TIMEOUT: Duration = Duration::from_secs(60);

/// Path of the `rotometer` binary (built once per test process).
pub fn binary() -> PathBuf {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        if let Ok(p) = std::env::var("ROTOMETER_BIN") {
            return PathBuf::from(p);
        }
        let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
        let mut build = escargot::CargoBuild::new()
            .manifest_path(manifest)
            .package("rotometer-server")
            .bin("rotometer");
        if !cfg!(debug_assertions) {
            build = build.release();
        }
        build.run().expect("building the rotometer binary").path().to_path_buf()
    })
    .clone()
}

/// The workspace root (real data is at `<root>/../shared/data`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A real recording from the shared data.
pub fn shared_data(rel: &str) -> PathBuf {
    workspace_root().join("../shared/data").join(rel)
}

/// Runs `rotometer token create --data-dir DIR --admin` and returns its last line.
pub fn create_admin_token(data_dir: &Path) -> String {
    let out = Command::new(binary())
        .args(["token", "create", "--admin", "--data-dir"])
        .arg(data_dir)
        .output()
        .expect("running rotometer token create");
    assert!(
        out.status.success(),
        "token create failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    stdout
        .lines()
        .last()
        .expect("token create printed nothing")
        .trim()
        .to_string()
}

/// A running server process.
#[derive(Debug)]
pub struct Server {
    child: Child,
    pub base: String,
    pub data_dir: PathBuf,
}

impl Server {
    /// Starts `rotometer serve --bind 127.0.0.1:0 --data-dir DIR` with extra env settings.
    pub fn start(data_dir: &Path, env: &[(&str, &str)]) -> Server {
        let mut cmd = Command::new(binary());
        cmd.args(["serve", "--bind", "127.0.0.1:0", "--data-dir"])
            .arg(data_dir)
            .env("ROTOMETER_WEB_DIR", data_dir.join("no-web"))
            .env("RUST_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        for (k, v) in env {
            cmd.env(k, v);
        }
        Self::spawn(cmd, data_dir)
    }

    /// Starts a prepared command that ends up running `rotometer serve` (a wrapper that sets up
    /// its file system first, say) and waits until it prints the address it listens on.
    pub fn spawn(mut cmd: Command, data_dir: &Path) -> Server {
        cmd.stdout(Stdio::piped());
        let mut child = cmd.spawn().expect("starting rotometer serve");
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut lines = BufReader::new(stdout).lines();
            while let Some(Ok(line)) = lines.next() {
                if let Some(addr) = line.strip_prefix("listening on ") {
                    let _ = tx.send(addr.trim().to_string());
                }
            }
        });
        let base = rx
            .recv_timeout(START_TIMEOUT)
            .unwrap_or_else(|_| panic!("server did not start within {START_TIMEOUT:?}"));
        Server {
            child,
            base,
            data_dir: data_dir.to_path_buf(),
        }
    }

    /// The server's process id (or its wrapper's, which `exec`s it).
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// SIGKILL: no shutdown handler runs.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// SIGTERM and wait for the process to exit; returns whether it exited successfully.
    pub fn terminate(&mut self, timeout: Duration) -> bool {
        let _ = Command::new("kill")
            .arg("-TERM")
            .arg(self.child.id().to_string())
            .status();
        let start = Instant::now();
        while start.elapsed() < timeout {
            if let Ok(Some(st)) = self.child.try_wait() {
                return st.success();
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        self.kill();
        false
    }

    pub fn client(&self, token: &str) -> Client {
        Client::new(&self.base, token)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.kill();
    }
}

/// An HTTP client bound to one server and token.
#[derive(Debug, Clone)]
pub struct Client {
    pub http: reqwest::Client,
    pub base: String,
    pub token: String,
}

/// Status and JSON body of a response.
#[derive(Debug)]
pub struct Reply {
    pub status: u16,
    pub content_type: String,
    pub json: serde_json::Value,
    pub text: String,
}

impl Reply {
    /// Asserts a problem+json error with this status; returns its detail.
    pub fn problem(&self, status: u16) -> String {
        assert_eq!(
            self.status, status,
            "expected {status}, got {}: {}",
            self.status, self.text
        );
        assert!(
            self.content_type.starts_with("application/problem+json"),
            "not problem+json: {} {}",
            self.content_type,
            self.text
        );
        let detail = self.json["detail"].as_str().unwrap_or_default().to_string();
        assert!(!detail.is_empty(), "problem without detail: {}", self.text);
        detail
    }
}

impl Client {
    pub fn new(base: &str, token: &str) -> Self {
        Client {
            http: reqwest::Client::builder()
                .timeout(Duration::from_secs(120))
                .build()
                .unwrap(),
            base: base.to_string(),
            token: token.to_string(),
        }
    }

    pub fn with_token(&self, token: &str) -> Self {
        Client {
            token: token.to_string(),
            ..self.clone()
        }
    }

    pub async fn send(&self, req: reqwest::RequestBuilder) -> Reply {
        let req = if self.token.is_empty() {
            req
        } else {
            req.bearer_auth(&self.token)
        };
        let resp = req.send().await.expect("request failed");
        let status = resp.status().as_u16();
        let content_type = resp
            .headers()
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or_default()
            .to_string();
        let text = resp.text().await.unwrap_or_default();
        let json = serde_json::from_str(&text).unwrap_or(serde_json::Value::Null);
        Reply {
            status,
            content_type,
            json,
            text,
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub async fn get(&self, path: &str) -> Reply {
        self.send(self.http.get(self.url(path))).await
    }
    pub async fn delete(&self, path: &str) -> Reply {
        self.send(self.http.delete(self.url(path))).await
    }
    pub async fn post(&self, path: &str, body: serde_json::Value) -> Reply {
        self.send(self.http.post(self.url(path)).json(&body)).await
    }
    pub async fn patch(&self, path: &str, body: serde_json::Value) -> Reply {
        self.send(self.http.patch(self.url(path)).json(&body)).await
    }
    pub async fn put_bytes(&self, path: &str, bytes: Vec<u8>) -> Reply {
        self.send(self.http.put(self.url(path)).body(bytes)).await
    }

    /// POST and expect 201; returns the body.
    pub async fn create(&self, path: &str, body: serde_json::Value) -> serde_json::Value {
        let r = self.post(path, body).await;
        assert_eq!(r.status, 201, "POST {path}: {}", r.text);
        r.json
    }

    /// Polls a job until it is `running` (every 5 ms: the tests that need this interrupt it).
    /// Fails when it already `succeeded`, with `too_fast` (the input was too short to catch it
    /// running), or when it has not started within `timeout`.
    pub async fn wait_running(&self, job_id: &str, timeout: Duration, too_fast: &str) {
        let start = Instant::now();
        loop {
            let j = self.get(&format!("/api/v1/jobs/{job_id}")).await;
            let state = j.json["state"].as_str().unwrap().to_string();
            assert_ne!(state, "succeeded", "{too_fast}");
            if state == "running" {
                return;
            }
            assert!(start.elapsed() < timeout, "job never started: {}", j.text);
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    }

    /// The audit log of `study` (`GET /studies/{study}/audit`, first page), oldest first.
    pub async fn audit(&self, study: &str) -> Vec<serde_json::Value> {
        let r = self.get(&format!("/api/v1/studies/{study}/audit")).await;
        assert_eq!(r.status, 200, "{}", r.text);
        r.json.as_array().expect("audit entries").clone()
    }

    /// Polls a job until it leaves queued/running; returns its final view.
    pub async fn wait_job(&self, job_id: &str, timeout: Duration) -> serde_json::Value {
        let start = Instant::now();
        loop {
            let r = self.get(&format!("/api/v1/jobs/{job_id}")).await;
            assert_eq!(r.status, 200, "{}", r.text);
            let state = r.json["state"].as_str().unwrap_or_default().to_string();
            if state != "queued" && state != "running" {
                return r.json;
            }
            assert!(
                start.elapsed() < timeout,
                "job {job_id} still {state} after {timeout:?}"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }
}

/// A study with two cohorts, a participant in each, and a device, created through the API.
#[derive(Debug, Clone)]
pub struct Fixture {
    pub study: String,
    pub cohort_a: String,
    pub cohort_b: String,
    pub participant_a: String,
    pub participant_b: String,
    pub device: String,
}

impl Fixture {
    pub async fn create(c: &Client, name: &str) -> Fixture {
        let study = c.create("/api/v1/studies", serde_json::json!({"name": name})).await["id"]
            .as_str()
            .unwrap()
            .to_string();
        let id = |v: serde_json::Value| v["id"].as_str().unwrap().to_string();
        let cohort_a = id(c
            .create(
                &format!("/api/v1/studies/{study}/cohorts"),
                serde_json::json!({"name": "patients"}),
            )
            .await);
        let cohort_b = id(c
            .create(
                &format!("/api/v1/studies/{study}/cohorts"),
                serde_json::json!({"name": "controls"}),
            )
            .await);
        let participant_a = id(c
            .create(
                &format!("/api/v1/studies/{study}/participants"),
                serde_json::json!({"code": "P001", "cohort_id": cohort_a, "handedness": "right"}),
            )
            .await);
        let participant_b = id(c
            .create(
                &format!("/api/v1/studies/{study}/participants"),
                serde_json::json!({"code": "C001", "cohort_id": cohort_b}),
            )
            .await);
        let device = id(c
            .create(
                &format!("/api/v1/studies/{study}/devices"),
                serde_json::json!({"serial": "DEV-1", "model": "sim"}),
            )
            .await);
        Fixture {
            study,
            cohort_a,
            cohort_b,
            participant_a,
            participant_b,
            device,
        }
    }

    pub fn upload_path(&self, participant: &str) -> String {
        format!("/api/v1/studies/{}/participants/{participant}/recordings", self.study)
    }
}

/// A small valid canonical CSV: `seconds` at `rate_hz`, standing still with gravity on z,
/// turning at `yaw_dps` about z. `seed` varies the bytes so files differ.
pub fn canonical_csv(seconds: f64, rate_hz: f64, yaw_dps: f64, seed: u32) -> Vec<u8> {
    let mut s = String::from("# device_id: DEV-1\n# start_time: 2024-05-01T10:00:00Z\n");
    s.push_str("t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps,mag_x_ut,mag_y_ut,mag_z_ut\n");
    let n = (seconds * rate_hz) as usize;
    for i in 0..n {
        let t = i as f64 / rate_hz;
        let jitter = ((i as u32).wrapping_mul(2654435761).wrapping_add(seed) % 1000) as f64 * 1e-6;
        s.push_str(&format!(
            "{t:.4},{:.6},{:.6},{:.6},{:.4},{:.4},{:.4},20.0,0.0,-40.0\n",
            jitter,
            -jitter,
            1.0 + jitter,
            0.0,
            0.0,
            yaw_dps
        ));
    }
    s.into_bytes()
}

/// SHA-256 hex of bytes.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    hex::encode(sha2::Sha256::digest(bytes))
}

/// Runs a Python 3 snippet with `args` (`sys.argv[1:]`): the outside SQLite client of the
/// durability tests (Python's `sqlite3` is an SQLite of its own, in another process, like the
/// `sqlite3` shell an operator would use). Returns its standard output; fails on a non-zero exit.
pub fn python(code: &str, args: &[&str]) -> String {
    let out = Command::new("python3")
        .arg("-c")
        .arg(code)
        .args(args)
        .output()
        .expect("running python3");
    assert!(
        out.status.success(),
        "python3 failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Number of files under `dir` (recursively).
pub fn count_files(dir: &Path) -> usize {
    let Ok(rd) = std::fs::read_dir(dir) else { return 0 };
    rd.flatten()
        .map(|e| {
            let p = e.path();
            if p.is_dir() { count_files(&p) } else { 1 }
        })
        .sum()
}

/// How long a refused or duplicate upload's staging file may take to go.
pub const STAGING_CLEANUP_TIMEOUT: Duration = Duration::from_secs(20);

/// Asserts that the data directory's staging area `dir/tmp` empties. Why wait: a refused or
/// duplicate upload's staging file is deleted on the blocking pool *after* the answer
/// (`storage::StagingFile`; unlinking 290 MB takes 0.16 s on a `discard`-mounted disk, which the
/// answer should not wait for), so right after a 4xx it may still be there. It must go, though:
/// one that is still there after [`STAGING_CLEANUP_TIMEOUT`] is a leak.
pub async fn assert_staging_empties(dir: &Path) {
    let tmp = dir.join("tmp");
    let start = Instant::now();
    while count_files(&tmp) > 0 {
        assert!(
            start.elapsed() < STAGING_CLEANUP_TIMEOUT,
            "a staging file was left behind: {} in {} after {:?}",
            count_files(&tmp),
            tmp.display(),
            STAGING_CLEANUP_TIMEOUT
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// Runs `rotometer analyze --json FLAGS FILE` (the offline analysis) and returns its document.
pub fn offline_analyze(file: &Path, flags: &[&str]) -> serde_json::Value {
    let out = Command::new(binary())
        .arg("analyze")
        .arg("--json")
        .args(flags)
        .arg(file)
        .output()
        .expect("running rotometer analyze");
    assert!(
        out.status.success(),
        "offline analyze of {} failed: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("analyze --json prints JSON")
}

/// Asserts that a server result (`GET /recordings/{rec}/result`) is the offline
/// `rotometer analyze --json` document for the same file and options, field by field and
/// exactly (floats included). The only differences allowed are what the server adds by design:
/// the `provenance` object, the calibration warning in `input.warnings` (kind `calibration`),
/// and `input.source`, which names the uploaded file rather than a local path.
pub fn assert_same_report(server: &serde_json::Value, offline: &serde_json::Value) {
    let mut s = server.clone();
    let mut o = offline.clone();
    assert!(
        s.as_object_mut().unwrap().remove("provenance").is_some(),
        "the server result has no provenance"
    );
    for doc in [&mut s, &mut o] {
        doc["input"]["source"] = serde_json::Value::Null;
    }
    if let Some(w) = s["input"]["warnings"].as_array_mut() {
        w.retain(|w| w["kind"] != "calibration");
    }
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&s), keys(&o), "server and offline documents have different fields");
    for (key, value) in o.as_object().unwrap() {
        if *value != s[key] {
            let show = |v: &serde_json::Value| {
                let t = v.to_string();
                if t.len() > 2000 {
                    format!("{}…", &t[..2000])
                } else {
                    t
                }
            };
            panic!(
                "server and offline '{key}' differ:\nserver:  {}\noffline: {}",
                show(&s[key]),
                show(value)
            );
        }
    }
}
