//! Walking decisions do not flip on noise: ±1 LSB of an AX6 (1/4096 g, 2000/32768 °/s) added
//! at random to every sample of the shared lower-back recordings changes the walking time by
//! less than 1 % and no count (property test); the CWA/CSV round trip is tested in
//! `ambulation_real.rs`.

use proptest::prelude::*;
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::report::AnalysisReport;
use rotometer_core::sample::Sample;
use rotometer_core::source::VecSource;

const ACC_LSB_G: f64 = 1.0 / 4096.0;
const GYR_LSB_DPS: f64 = 2000.0 / 32768.0;

const FILES: [&str; 2] = [
    "mobilised-lab-ha001/HA_001_Test11_Trial1.csv",
    "mobilised-lab-ha002/HA_002_Test11_Trial1.csv",
];

fn load(rel: &str) -> (rotometer_core::recording::RecordingMeta, Vec<Sample>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data")
        .join(rel);
    let mut src = rotometer_core::formats::open_path(&path, None).unwrap_or_else(|e| panic!("{e}"));
    let meta = src.meta().clone();
    (meta, rotometer_core::source::read_all(&mut *src).unwrap())
}

fn run(meta: &rotometer_core::recording::RecordingMeta, samples: Vec<Sample>) -> AnalysisReport {
    let config = AnalysisConfig {
        method: Some(Method::Imu),
        ..AnalysisConfig::default()
    };
    analyze(&mut VecSource::new(meta.clone(), samples), &config, &mut NoObserver).unwrap()
}

/// −1, 0 or +1 from a 64-bit state (SplitMix64), so a case is reproducible from its seed.
fn lsb_steps(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed;
    move || {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) % 3) as f64 - 1.0
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn one_lsb_of_noise_changes_no_count_and_under_one_percent_of_walking(seed in any::<u64>(), which in 0usize..2) {
        let (meta, samples) = load(FILES[which]);
        let base = run(&meta, samples.clone());
        let mut step = lsb_steps(seed);
        let noisy: Vec<Sample> = samples
            .into_iter()
            .map(|s| Sample {
                acc_g: s.acc_g.map(|v| v + step() * ACC_LSB_G),
                gyr_dps: s.gyr_dps.map(|v| v + step() * GYR_LSB_DPS),
                ..s
            })
            .collect();
        let other = run(&meta, noisy);
        prop_assert_eq!(&other.counts, &base.counts, "{}", FILES[which]);
        let (w0, w1) = (
            base.ambulation.as_ref().unwrap().walking_s,
            other.ambulation.as_ref().unwrap().walking_s,
        );
        prop_assert!((w1 - w0).abs() < 0.01 * w0, "{}: walking {w0:.2} s -> {w1:.2} s", FILES[which]);
    }
}
