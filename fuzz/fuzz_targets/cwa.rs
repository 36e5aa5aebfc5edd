//! Arbitrary bytes through the CWA reader (and format detection): must return samples or an
//! error, never panic, and delivered times must strictly increase.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rotometer_core::formats::{CwaOptions, CwaReader, CwaTiming};
use rotometer_core::source::SampleSource;

fuzz_target!(|data: &[u8]| {
    for timing in [CwaTiming::Converter, CwaTiming::Fractional] {
        let Ok(mut r) = CwaReader::new(std::io::Cursor::new(data), "fuzz.cwa", CwaOptions { timing }) else {
            continue;
        };
        let mut out = Vec::new();
        let mut last = f64::NEG_INFINITY;
        loop {
            out.clear();
            match r.read_block(&mut out, 97) {
                Ok(0) | Err(_) => break,
                Ok(_) => {
                    for s in &out {
                        assert!(s.t_s > last, "time not increasing: {} after {last}", s.t_s);
                        assert!(s.t_s.is_finite());
                        last = s.t_s;
                    }
                }
            }
        }
        let _ = r.warnings();
    }
});
