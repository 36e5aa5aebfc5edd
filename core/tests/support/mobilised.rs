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

/// The AX3 walk of 610 steps as converted by OpenMovement's `cwa-convert`
/// (`time,ax,ay,az`, time as `YYYY-MM-DD hh:mm:ss.fff`), rotated to a body frame whose z is
/// the mean-gravity axis (placement unknown). Returns the samples and the mounting found.
pub fn load_610_steps_convert_csv() -> (Vec<Sample>, Mounting) {
    let path = data_dir().join("axivity/example-610-steps.cwa-convert.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut raw = Vec::new();
    let mut t_first = None;
    let mut day_offset = 0.0;
    let mut prev = f64::NEG_INFINITY;
    for (i, line) in text.lines().enumerate() {
        let mut it = line.split(',');
        let ts = it.next().unwrap_or("");
        let clock = ts
            .split(' ')
            .nth(1)
            .unwrap_or_else(|| panic!("{}:{}: bad time", path.display(), i + 1));
        let hms: Vec<f64> = clock.split(':').map(|x| x.parse().unwrap()).collect();
        let mut t = hms[0] * 3600.0 + hms[1] * 60.0 + hms[2] + day_offset;
        if t < prev - 43_200.0 {
            day_offset += 86_400.0;
            t += 86_400.0;
        }
        prev = t;
        let t0 = *t_first.get_or_insert(t);
        let a: Vec<f64> = it.map(|x| x.parse().unwrap()).collect();
        raw.push(Sample {
            t_s: t - t0,
            acc_g: [a[0], a[1], a[2]],
            gyr_dps: [0.0; 3],
            mag_ut: None,
        });
    }
    let n = raw.len() as f64;
    let mut mean = [0.0; 3];
    for s in &raw {
        for k in 0..3 {
            mean[k] += s.acc_g[k] / n;
        }
    }
    let m = rotometer_core::mounting::detect_vertical(mean);
    (raw.iter().map(|s| m.apply(s)).collect(), m)
}

/// The AX3 walk of 610 steps read from the `.cwa` file by the product's reader, rotated like
/// [`load_610_steps_convert_csv`].
pub fn load_610_steps_cwa() -> (Vec<Sample>, Mounting) {
    let path = data_dir().join("axivity/example-610-steps.cwa");
    let mut src = rotometer_core::formats::open_path(&path, None).unwrap_or_else(|e| panic!("{e}"));
    let raw = rotometer_core::source::read_all(&mut src).unwrap_or_else(|e| panic!("{e}"));
    let n = raw.len() as f64;
    let mut mean = [0.0; 3];
    for s in &raw {
        for k in 0..3 {
            mean[k] += s.acc_g[k] / n;
        }
    }
    let m = rotometer_core::mounting::detect_vertical(mean);
    (raw.iter().map(|s| m.apply(s)).collect(), m)
}
