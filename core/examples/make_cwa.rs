//! Writes a synthetic AX6 CWA file (100 Hz, 16-bit gyro + accel) for speed measurements:
//! `cargo run --release -p rotometer-core --example make_cwa -- OUT.cwa SAMPLES`
//! (60 480 000 samples = 7 days at 100 Hz, 774 MB).

use rotometer_core::formats::cwa::writer::{CwaWriter, CwaWriterConfig};

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let out = args.next().expect("usage: make_cwa OUT.cwa SAMPLES");
    let n: u64 = args
        .next()
        .map_or(60_480_000, |s| s.parse().expect("SAMPLES is a number"));
    let start = jiff::civil::date(2024, 1, 1).at(8, 0, 0, 0);
    let file = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&out)?);
    let mut w = CwaWriter::new(file, CwaWriterConfig::ax6_100hz(start))?;
    for i in 0..n {
        let v = |k: u64| (((i * 7919 + k * 104_729) % 4001) as i32 - 2000) as i16;
        w.push([v(0), v(1), v(2), v(3), v(4), v(5), 0, 0, 0])?;
    }
    w.finish()?;
    println!("wrote {n} samples to {out}");
    Ok(())
}
