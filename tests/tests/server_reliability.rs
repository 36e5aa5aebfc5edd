//! A simulated study with a known bias per participant and a known day-to-day variance: the
//! participant summaries recover each participant's LI, their bootstrap CIs cover the truth of
//! the days simulated, and the cohort's ICC of day LIs matches the reliability simulated.
//!
//! Each participant-day is one `rotometer simulate` recording of walking bouts with walking
//! 90° turns whose direction is drawn with that day's right-turn probability.

use rotometer_e2e::*;
use serde_json::{Value, json};
use std::process::Command;
use std::time::Duration;

const PARTICIPANTS: usize = 10;
const DAYS: usize = 3;
const BOUTS_PER_DAY: usize = 8;
const TURNS_PER_BOUT: usize = 4;

/// xorshift64*: the test's own reproducible draws.
struct Draws(u64);
impl Draws {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.unit().max(1e-12), self.unit());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// The path of one day: bouts of walking with turns (right with probability `p_right`),
/// separated by standing; returns the path and the turns' directions (true = right).
fn day_path(p_right: f64, draws: &mut Draws) -> (Vec<Value>, Vec<bool>) {
    let mut path = vec![json!({"kind": "pause", "duration_s": 5.0, "posture": "stand"})];
    let mut turns = Vec::new();
    for _ in 0..BOUTS_PER_DAY {
        path.push(json!({"kind": "walk", "duration_s": 8.0}));
        for _ in 0..TURNS_PER_BOUT {
            let right = draws.unit() < p_right;
            turns.push(right);
            path.push(json!({"kind": "turn", "angle_deg": if right { -90.0 } else { 90.0 }, "on_spot": false}));
            path.push(json!({"kind": "walk", "duration_s": 6.0}));
        }
        path.push(json!({"kind": "pause", "duration_s": 15.0, "posture": "stand"}));
    }
    (path, turns)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_simulated_study_recovers_bias_uncertainty_and_reliability() {
    let dir = tempfile::tempdir().unwrap();
    let files = tempfile::tempdir().unwrap();
    let admin = create_admin_token(dir.path());
    let server = Server::start(dir.path(), &[]);
    let c = server.client(&admin);
    let fx = Fixture::create(&c, "reliability").await;
    let base: Value = serde_json::from_slice(
        &Command::new(binary())
            .args(["simulate", "--preset", "walk", "--print-scenario"])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();

    let mut draws = Draws(0x5eed_1234_abcd);
    let mut truth = Vec::new(); // per participant: (id, true LI of the turns simulated, day LIs)
    let mut jobs = Vec::new();
    for i in 0..PARTICIPANTS {
        let p_right = 0.2 + 0.6 * i as f64 / (PARTICIPANTS - 1) as f64;
        let code = format!("S{i:02}");
        let pid = c
            .create(
                &format!("/api/v1/studies/{}/participants", fx.study),
                json!({"code": code, "cohort_id": fx.cohort_a}),
            )
            .await["id"]
            .as_str()
            .unwrap()
            .to_string();
        let (mut right, mut all) = (0usize, 0usize);
        let mut day_lis = Vec::new();
        for d in 0..DAYS {
            let p_day = (p_right + 0.08 * draws.normal()).clamp(0.02, 0.98);
            let (path, turns) = day_path(p_day, &mut draws);
            let r = turns.iter().filter(|&&t| t).count();
            right += r;
            all += turns.len();
            day_lis.push((2.0 * r as f64 - turns.len() as f64) / turns.len() as f64);
            let mut sc = base.clone();
            sc["path"] = Value::Array(path);
            sc["name"] = json!(format!("{code}-day{d}"));
            let scenario = files.path().join(format!("{code}-{d}.json"));
            std::fs::write(&scenario, sc.to_string()).unwrap();
            let csv = files.path().join(format!("{code}-{d}.csv"));
            let out = Command::new(binary())
                .args(["simulate", "--scenario"])
                .arg(&scenario)
                .args(["--seed", &(100 + i * 10 + d).to_string(), "--out"])
                .arg(&csv)
                .output()
                .unwrap();
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
            // Each day its own date.
            let text = std::fs::read_to_string(&csv).unwrap();
            let dated = format!("# start_time: 2024-05-{:02}T09:00:00Z\n{text}", d + 1);
            let up = c.put_bytes(&fx.upload_path(&pid), dated.into_bytes()).await;
            assert_eq!(up.status, 201, "{}", up.text);
            jobs.push(up.json["job"]["id"].as_str().unwrap().to_string());
        }
        truth.push((pid, (2.0 * right as f64 - all as f64) / all as f64, day_lis));
    }
    for j in &jobs {
        let done = c.wait_job(j, Duration::from_secs(300)).await;
        assert_eq!(done["state"], "succeeded", "{done}");
    }

    let mut covered = 0;
    for (pid, true_li, day_lis) in &truth {
        let s = c
            .get(&format!(
                "/api/v1/studies/{}/participants/{pid}/summary?min_walking_s_per_day=60",
                fx.study
            ))
            .await;
        assert_eq!(s.status, 200, "{}", s.text);
        let level = &s.json["levels"][0];
        assert_eq!(level["level_deg"], 90);
        let li = level["laterality_index"].as_f64().unwrap();
        assert!((li - true_li).abs() < 0.1, "{pid}: LI {li} for {true_li} simulated");
        let u = &s.json["uncertainty"]["levels"][0];
        let ci = &u["li_ci_bootstrap"];
        assert_eq!(ci["n_days"], DAYS, "{}", s.text);
        assert_eq!(
            ci["n_bouts"].as_u64().unwrap() as usize,
            DAYS * BOUTS_PER_DAY,
            "{}",
            s.text
        );
        assert_eq!(ci["seed"].as_u64(), Some(20_154_704));
        let (lo, hi) = (ci["lower"].as_f64().unwrap(), ci["upper"].as_f64().unwrap());
        assert!(lo <= li && li <= hi, "{pid}: {lo}..{hi} around {li}");
        if lo <= *true_li && *true_li <= hi {
            covered += 1;
        }
        assert!(u["p_value"].is_number() && u["p_value_test"].as_str().unwrap().contains("quasi-binomial"));
        let days = u["days"].as_array().unwrap();
        assert_eq!(days.len(), DAYS);
        for (d, want) in days.iter().zip(day_lis) {
            assert_eq!(d["included"], true, "{d}");
            assert!(
                (d["laterality_index"].as_f64().unwrap() - want).abs() < 0.2,
                "{d} vs {want}"
            );
        }
        assert_eq!(s.json["uncertainty"]["min_walking_s_per_day"], 60.0);
    }
    assert!(
        covered >= PARTICIPANTS - 2,
        "{covered} of {PARTICIPANTS} bootstrap CIs cover the simulated LI"
    );

    // Reliability: biases spread over LI −0.6 … 0.6 against a day SD of ~0.16 in share: the
    // participants' bias is a trait, the ICC of the day LIs high.
    let cohort = c
        .get(&format!(
            "/api/v1/studies/{}/cohorts/{}/summary?min_walking_s_per_day=60",
            fx.study, fx.cohort_a
        ))
        .await;
    assert_eq!(cohort.status, 200, "{}", cohort.text);
    let r = &cohort.json["reliability"]["levels"][0];
    let icc = &r["icc_days"];
    assert_eq!(
        (icc["n"].as_u64(), icc["k"].as_u64()),
        (Some(PARTICIPANTS as u64), Some(DAYS as u64)),
        "{r}"
    );
    // Expected ICC: between-participant variance of the day LIs against it plus the day-to-day
    // and binomial variance of a day's 32 turns.
    let between = {
        let lis: Vec<f64> = truth.iter().map(|t| t.1).collect();
        let m = lis.iter().sum::<f64>() / lis.len() as f64;
        lis.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (lis.len() - 1) as f64
    };
    let within = (2.0 * 0.08f64).powi(2) + 4.0 * 0.25 / (BOUTS_PER_DAY * TURNS_PER_BOUT) as f64;
    let expected = between / (between + within);
    let got = icc["icc2_1"]["icc"].as_f64().unwrap();
    assert!(
        icc["icc2_1"]["lower"].as_f64().unwrap() <= expected && expected <= icc["icc2_1"]["upper"].as_f64().unwrap(),
        "ICC {got} (CI {}) for {expected:.2} simulated",
        icc["icc2_1"]
    );
    assert!(got > 0.5, "{r}");
    assert!(r["split_half"]["spearman_brown"].as_f64().unwrap() > 0.5, "{r}");
    let re = &r["random_effects"];
    assert_eq!(re["n"], PARTICIPANTS);
    let mean_true = truth.iter().map(|t| t.1).sum::<f64>() / PARTICIPANTS as f64;
    assert!(
        (re["laterality_index"].as_f64().unwrap() - mean_true).abs() < 0.15,
        "{re} vs {mean_true}"
    );

    // The same in the CSV exports.
    let export = |name: &str| {
        let c = c.clone();
        let url = format!("/api/v1/studies/{}/export/{name}?min_walking_s_per_day=60", fx.study);
        let name = name.to_string();
        async move {
            let r = c.get(&url).await;
            assert_eq!(r.status, 200, "{name}: {}", r.text);
            r.text
        }
    };
    let summary = export("summary.csv").await;
    let header: Vec<&str> = summary.lines().next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no {name} column"))
    };
    let (lo, days_in, level) = (col("li_ci_bootstrap_lower"), col("days_included"), col("level_deg"));
    let at90: Vec<Vec<&str>> = summary
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[level] == "90")
        .collect();
    assert_eq!(at90.len(), PARTICIPANTS);
    assert!(
        at90.iter().all(|f| !f[lo].is_empty() && f[days_in] == DAYS.to_string()),
        "{summary}"
    );
    let days = export("days.csv").await;
    assert_eq!(
        days.lines().filter(|l| l.contains(",90,")).count(),
        PARTICIPANTS * DAYS,
        "{days}"
    );
    let rel = export("reliability.csv").await;
    let row = rel
        .lines()
        .find(|l| l.starts_with("patients,90,"))
        .unwrap_or_else(|| panic!("{rel}"));
    let icc2: f64 = row.split(',').nth(4).unwrap().parse().unwrap();
    assert!((icc2 - got).abs() < 1e-12, "{row}");
}
