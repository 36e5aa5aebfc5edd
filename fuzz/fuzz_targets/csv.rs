//! Arbitrary bytes through detection and the CSV readers: the canonical layout (with and without
//! a gzip wrapper) and a mapped layout. Must never panic; delivered times strictly increase.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rotometer_core::formats::{Mapping, open_reader};
use rotometer_core::source::SampleSource;

fn drain(mut src: rotometer_core::formats::BoxedSource) {
    let mut out = Vec::new();
    let mut last = f64::NEG_INFINITY;
    loop {
        out.clear();
        match src.read_block(&mut out, 61) {
            Ok(0) | Err(_) => break,
            Ok(_) => {
                for s in &out {
                    assert!(s.t_s > last, "time not increasing: {} after {last}", s.t_s);
                    last = s.t_s;
                }
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    if let Ok(src) = open_reader(std::io::Cursor::new(data.to_vec()), "fuzz.csv", None) {
        drain(src);
    }
    let mapping = Mapping::from_json(
        r##"{"delimiter": ";", "skip_lines": 1, "units_row": true, "comment": "#",
            "time": {"column": "time", "form": "iso8601"},
            "acc": {"columns": ["ax", "ay", 3], "unit": "m/s^2"},
            "gyr": {"columns": [4, 5, "gz"], "unit": "rad/s"},
            "mag": {"columns": ["mx", "my", "mz"], "unit": "mG"}}"##,
        "fuzz-mapping",
    )
    .expect("valid mapping");
    if let Ok(src) = open_reader(std::io::Cursor::new(data.to_vec()), "fuzz.csv", Some(&mapping)) {
        drain(src);
    }
});
