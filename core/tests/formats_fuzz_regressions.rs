//! The fuzz targets' seeds and every crasher the fuzzers found (files under
//! `tests/fuzz_regressions/{cwa,csv}/`), run through the same checks as `fuzz/fuzz_targets/`:
//! no panic, and delivered sample times strictly increase. Seeds must also give their expected
//! outcome (the valid ones open and deliver samples).

mod fuzz_seeds;

use rotometer_core::formats::{BoxedSource, CwaOptions, CwaReader, CwaTiming, Mapping, open_reader};
use rotometer_core::source::SampleSource;
use std::path::PathBuf;

/// Reads to the end; returns delivered samples, or `None` if reading failed.
fn drain(src: &mut dyn SampleSource, block: usize) -> Option<usize> {
    let mut out = Vec::new();
    let mut last = f64::NEG_INFINITY;
    let mut n = 0;
    loop {
        out.clear();
        match src.read_block(&mut out, block) {
            Ok(0) => return Some(n),
            Err(_) => return None,
            Ok(k) => {
                for s in &out {
                    assert!(s.t_s > last && s.t_s.is_finite(), "time {} after {last}", s.t_s);
                    last = s.t_s;
                }
                n += k;
            }
        }
    }
}

fn cwa_target(data: &[u8]) -> Option<usize> {
    let mut first = None;
    for timing in [CwaTiming::Converter, CwaTiming::Fractional] {
        if let Ok(mut r) = CwaReader::new(std::io::Cursor::new(data), "fuzz.cwa", CwaOptions { timing }) {
            let n = drain(&mut r, 97);
            first = first.or(Some(n));
        }
    }
    first.flatten()
}

fn fuzz_mapping() -> Mapping {
    Mapping::from_json(
        r##"{"delimiter": ";", "skip_lines": 1, "units_row": true, "comment": "#",
            "time": {"column": "time", "form": "iso8601"},
            "acc": {"columns": ["ax", "ay", 3], "unit": "m/s^2"},
            "gyr": {"columns": [4, 5, "gz"], "unit": "rad/s"},
            "mag": {"columns": ["mx", "my", "mz"], "unit": "mG"}}"##,
        "fuzz-mapping",
    )
    .unwrap()
}

fn csv_target(data: &[u8]) -> (Option<usize>, Option<usize>) {
    let open = |m: Option<&Mapping>| -> Option<usize> {
        let mut src: BoxedSource = open_reader(std::io::Cursor::new(data.to_vec()), "fuzz.csv", m).ok()?;
        drain(&mut *src, 61)
    };
    (open(None), open(Some(&fuzz_mapping())))
}

fn crashers(dir: &str) -> Vec<(String, Vec<u8>)> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz_regressions")
        .join(dir);
    let mut v: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_some_and(|n| n != ".gitkeep" && n != "README.md"))
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn cwa_seeds_behave() {
    let got: Vec<(String, Option<usize>)> = fuzz_seeds::cwa_seeds()
        .into_iter()
        .map(|(name, bytes)| (name, cwa_target(&bytes)))
        .collect();
    let expect = |name: &str| got.iter().find(|(n, _)| n == name).unwrap().1;
    assert_eq!(expect("ax6.cwa"), Some(130));
    assert_eq!(expect("ax3-packed.cwa"), Some(250));
    assert_eq!(expect("ax6-9axis.cwa"), Some(60));
    assert_eq!(expect("ax6-truncated.cwa"), Some(120));
    assert_eq!(expect("ax3-flipped.cwa"), Some(130));
    assert_eq!(expect("ax6-9axes-claimed.cwa"), Some(90));
    assert_eq!(expect("ax6-gap.cwa"), Some(90));
    assert_eq!(expect("header-only.cwa"), None);
}

/// A seed's name and what the CSV target made of it.
type SeedOutcome = (String, (Option<usize>, Option<usize>));

#[test]
fn csv_seeds_behave() {
    let got: Vec<SeedOutcome> = fuzz_seeds::csv_seeds()
        .into_iter()
        .map(|(name, bytes)| (name, csv_target(&bytes)))
        .collect();
    let expect = |name: &str| got.iter().find(|(n, _)| n == name).unwrap().1;
    assert_eq!(expect("canonical.csv").0, Some(3));
    assert_eq!(expect("canonical-mag.csv").0, Some(2));
    assert_eq!(expect("canonical.csv.gz").0, Some(3));
    assert_eq!(expect("mapped.csv"), (None, Some(3)));
    assert_eq!(expect("backwards.csv").0, None);
    assert_eq!(expect("ragged.csv").0, None);
}

#[test]
fn fuzz_crashers_no_longer_crash() {
    for (name, bytes) in crashers("cwa") {
        eprintln!("cwa crasher {name}");
        let _ = cwa_target(&bytes);
    }
    for (name, bytes) in crashers("csv") {
        eprintln!("csv crasher {name}");
        let _ = csv_target(&bytes);
    }
}
