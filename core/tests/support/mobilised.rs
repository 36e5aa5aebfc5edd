//! Loads the shared Mobilise-D lower-back recordings (`../shared/data/mobilised-lab-ha001/`) for
//! tests and the evaluation example. Shared by `tests/ambulation_real.rs` and
//! `examples/ambulation_eval.rs` (included with `#[path]`).

#![allow(dead_code)]

use rotometer_core::mounting::Mounting;
use rotometer_core::sample::Sample;
use std::path::PathBuf;

/// The three recordings with INDIP reference bouts.
pub const RECORDINGS: [&str; 3] = ["HA_001_Test11_Trial1", "HA_001_Test5_Trial1", "HA_001_Test5_Trial2"];

/// `../shared/data` relative to the workspace root.
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data")
}

pub struct Recording {
    pub name: String,
    /// Body-frame samples (sensor +x is up: mounting `-z,y,x`).
    pub samples: Vec<Sample>,
    pub indip_bouts: Vec<(f64, f64)>,
    pub stereophoto_bouts: Vec<(f64, f64)>,
}

fn bouts(v: &serde_json::Value, path: &[&str]) -> Vec<(f64, f64)> {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_array()
        .unwrap_or_else(|| panic!("reference field {path:?} missing"))
        .iter()
        .map(|b| (b[0].as_f64().unwrap(), b[1].as_f64().unwrap()))
        .collect()
}

pub fn load(name: &str) -> Recording {
    let dir = data_dir().join("mobilised-lab-ha001");
    let csv_path = dir.join(format!("{name}.csv"));
    let mut rd = csv::Reader::from_path(&csv_path).unwrap_or_else(|e| panic!("{}: {e}", csv_path.display()));
    let spec: rotometer_core::mounting::MountingSpec = "-z,y,x".parse().unwrap();
    let rotometer_core::mounting::MountingSpec::Fixed(m) = spec else {
        unreachable!()
    };
    let m: Mounting = m;
    let mut samples = Vec::new();
    for (i, rec) in rd.records().enumerate() {
        let rec = rec.unwrap_or_else(|e| panic!("{}:{}: {e}", csv_path.display(), i + 2));
        let f = |k: usize| -> f64 {
            rec[k]
                .parse()
                .unwrap_or_else(|e| panic!("{}:{} field {k}: {e}", csv_path.display(), i + 2))
        };
        let s = Sample {
            t_s: f(0),
            acc_g: [f(1), f(2), f(3)],
            gyr_dps: [f(4), f(5), f(6)],
            mag_ut: Some([f(7), f(8), f(9)]),
        };
        samples.push(m.apply(&s));
    }
    let ref_path = dir.join(format!("{name}.ref.json"));
    let text = std::fs::read_to_string(&ref_path).unwrap_or_else(|e| panic!("{}: {e}", ref_path.display()));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    Recording {
        name: name.to_string(),
        samples,
        indip_bouts: bouts(&v, &["standards", "INDIP", "walking_bouts"]),
        stereophoto_bouts: bouts(&v, &["standards", "Stereophoto", "walking_bouts"]),
    }
}
