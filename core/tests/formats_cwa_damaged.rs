//! Damaged and unusual CWA files: each gives a specific warning or error, never a panic, and
//! the good data around the damage is kept with its true times (gaps stay gaps).

mod common;

use common::shared_data;
use rotometer_core::ReadError;
use rotometer_core::formats::cwa::sector::SECTOR_LEN;
use rotometer_core::formats::cwa::writer::{CwaWriter, CwaWriterConfig, fix_checksum};
use rotometer_core::formats::{CwaOptions, CwaReader, open_reader};
use rotometer_core::sample::Sample;
use rotometer_core::source::{SampleSource, read_all};
use std::io::Cursor;

const HEADER: usize = 1024;
/// Samples per sector in the AX6 file, and its period.
const AX6_PER_SECTOR: usize = 40;
const PERIOD_S: f64 = 0.01;

fn ha001() -> Vec<u8> {
    std::fs::read(shared_data("axivity/HA_001_Test11_Trial1.ax6.cwa")).unwrap()
}

fn read(bytes: Vec<u8>) -> Result<(Vec<Sample>, Vec<rotometer_core::Warning>), ReadError> {
    let mut r = CwaReader::new(Cursor::new(bytes), "test.cwa", CwaOptions::default())?;
    let s = read_all(&mut r)?;
    Ok((s, r.warnings().to_vec()))
}

fn sector_at(i: usize) -> std::ops::Range<usize> {
    HEADER + i * SECTOR_LEN..HEADER + (i + 1) * SECTOR_LEN
}

fn error_text(e: ReadError) -> String {
    e.to_string()
}

#[test]
fn truncated_mid_sector_reads_to_last_whole_sector() {
    let full = read(ha001()).unwrap().0;
    let mut bytes = ha001();
    let cut = bytes.len() - 200;
    bytes.truncate(cut);
    let (samples, warnings) = read(bytes).unwrap();
    // The last sector (39 samples) is incomplete and dropped; everything before is intact.
    assert_eq!(samples.len(), full.len() - 39);
    assert_eq!(&samples[..], &full[..samples.len()]);
    let w = warnings
        .iter()
        .find(|w| w.kind == "truncated")
        .expect("truncation warning");
    assert!(w.message.contains("312 bytes into sector 343"), "{}", w.message);
    assert!(
        w.message.contains(&format!("byte {}", HEADER + 343 * SECTOR_LEN)),
        "{}",
        w.message
    );
}

#[test]
fn truncated_inside_header_is_an_error() {
    let mut bytes = ha001();
    bytes.truncate(500);
    let e = error_text(read(bytes).unwrap_err());
    assert!(e.contains("500 bytes, inside the 1024-byte CWA header"), "{e}");
}

#[test]
fn header_only_is_an_error() {
    let mut bytes = ha001();
    bytes.truncate(HEADER);
    let e = error_text(read(bytes).unwrap_err());
    assert!(e.contains("no data sectors"), "{e}");
}

#[test]
fn flipped_byte_skips_the_sector_and_keeps_the_gap() {
    let full = read(ha001()).unwrap().0;
    let mut bytes = ha001();
    let bad = 100;
    bytes[sector_at(bad).start + 200] ^= 0x10;
    let (samples, warnings) = read(bytes).unwrap();
    assert_eq!(samples.len(), full.len() - AX6_PER_SECTOR);
    let w = warnings
        .iter()
        .find(|w| w.kind == "corrupt_sector")
        .expect("corrupt sector warning");
    assert!(w.message.contains("1 sector skipped"), "{}", w.message);
    assert!(
        w.message
            .contains(&format!("sector {bad} (byte {})", sector_at(bad).start)),
        "{}",
        w.message
    );
    assert!(w.message.contains("checksum mismatch"), "{}", w.message);
    // Samples before and after the hole are exactly those of the intact file: the next sector
    // keeps its own times, it is not stretched over the missing 0.4 s.
    let k = bad * AX6_PER_SECTOR;
    assert_eq!(&samples[..k], &full[..k]);
    assert_eq!(&samples[k..], &full[k + AX6_PER_SECTOR..]);
    let gap = samples[k].t_s - samples[k - 1].t_s;
    assert!(
        (gap - (AX6_PER_SECTOR + 1) as f64 * PERIOD_S).abs() < 0.011,
        "gap {gap}"
    );
    assert!((w.t_s.unwrap() - samples[k - 1].t_s - PERIOD_S).abs() < 0.002);
}

/// A `sampleRate` byte damaged to 0 made the sector an "old-format" one, which has no checksum:
/// it was decoded with its `timestampOffset` as a frequency (65 500 Hz), its 40 samples
/// squeezed into 0.6 ms and the next sector stretched. It is a damaged sector
/// like any other: skipped, a gap, the rest intact — whether its frequency field is then
/// impossible (above 3200 Hz) or plausible (100 Hz, caught as old format among new).
#[test]
fn a_zeroed_rate_byte_is_a_damaged_sector_not_an_old_format_one() {
    let full = read(ha001()).unwrap().0;
    for (bad, offset_field) in [(10usize, None), (200, None), (10, Some(100u16)), (200, Some(50))] {
        let mut bytes = ha001();
        let at = sector_at(bad).start;
        bytes[at + 24] = 0;
        if let Some(v) = offset_field {
            bytes[at + 26..at + 28].copy_from_slice(&v.to_le_bytes());
        }
        let (samples, warnings) = read(bytes).unwrap();
        let case = format!("sector {bad}, frequency field {offset_field:?}");
        assert_eq!(samples.len(), full.len() - AX6_PER_SECTOR, "{case}");
        let w = warnings
            .iter()
            .find(|w| w.kind == "corrupt_sector")
            .expect("corrupt sector warning");
        assert!(w.message.contains("pre-2012 format"), "{case}: {}", w.message);
        assert!(w.message.contains("1 sector skipped"), "{case}: {}", w.message);
        assert!(
            !warnings.iter().any(|w| w.kind == "format_change"),
            "{case}: {warnings:?}"
        );
        // Every other sample as in the intact file (times to rounding: after a gap the next
        // sector's times are counted from its own start).
        let kept = full[..bad * AX6_PER_SECTOR]
            .iter()
            .chain(&full[(bad + 1) * AX6_PER_SECTOR..]);
        for (i, (got, want)) in samples.iter().zip(kept).enumerate() {
            assert!(
                got.acc_g == want.acc_g && got.gyr_dps == want.gyr_dps && (got.t_s - want.t_s).abs() < 1e-9,
                "{case}: sample {i}: {got:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn a_run_of_corrupt_sectors_is_one_warning() {
    let mut bytes = ha001();
    for i in 10..15 {
        bytes[sector_at(i).start + 40] ^= 0xff;
    }
    let (samples, warnings) = read(bytes).unwrap();
    assert_eq!(samples.len(), 13_759 - 5 * AX6_PER_SECTOR);
    let corrupt: Vec<_> = warnings.iter().filter(|w| w.kind == "corrupt_sector").collect();
    assert_eq!(corrupt.len(), 1, "{corrupt:?}");
    assert!(
        corrupt[0].message.contains("5 sectors skipped: sectors 10–14"),
        "{}",
        corrupt[0].message
    );
    assert!(
        corrupt[0].message.contains("(2.000 s)") || corrupt[0].message.contains("(2.0"),
        "{}",
        corrupt[0].message
    );
}

#[test]
fn missing_sector_is_a_sequence_gap() {
    let mut bytes = ha001();
    bytes.drain(sector_at(50));
    let (samples, warnings) = read(bytes).unwrap();
    assert_eq!(samples.len(), 13_759 - AX6_PER_SECTOR);
    let w = warnings.iter().find(|w| w.kind == "gap").expect("gap warning");
    assert!(w.message.contains("jumps from 49 to 51"), "{}", w.message);
    assert!(w.message.contains("1 sector missing"), "{}", w.message);
    let k = 50 * AX6_PER_SECTOR;
    let gap = samples[k].t_s - samples[k - 1].t_s;
    assert!(gap > 0.4 && gap < 0.42, "gap {gap}");
}

#[test]
fn nine_axes_declared_with_data_for_three() {
    // Every sector claims 9 axes of 16 bits (18 bytes per sample) but keeps its 40 samples:
    // 720 bytes would be needed, a sector holds 480. The checksum is made valid so the
    // layout check, not the checksum, must catch it.
    let mut bytes = ha001();
    let n = (bytes.len() - HEADER) / SECTOR_LEN;
    for i in 0..n {
        let r = sector_at(i);
        let s: &mut [u8; SECTOR_LEN] = (&mut bytes[r]).try_into().unwrap();
        s[25] = 0x92;
        fix_checksum(s);
    }
    let e = error_text(read(bytes.clone()).unwrap_err());
    assert!(
        e.contains("sampleCount 40 of 9-axis samples needs 720 bytes, a sector holds 480"),
        "{e}"
    );
    assert!(e.contains("@byte 1024"), "{e}");
    assert!(e.contains("none of the 344 sectors holds readable samples"), "{e}");

    // Only one sector so damaged: it is skipped like a corrupt one.
    let mut bytes = ha001();
    let s: &mut [u8; SECTOR_LEN] = (&mut bytes[sector_at(7)]).try_into().unwrap();
    s[25] = 0x92;
    fix_checksum(s);
    let (samples, warnings) = read(bytes).unwrap();
    assert_eq!(samples.len(), 13_759 - AX6_PER_SECTOR);
    assert!(
        warnings
            .iter()
            .any(|w| w.kind == "corrupt_sector" && w.message.contains("needs 720 bytes"))
    );
}

#[test]
fn header_declaring_a_magnetometer_the_data_lacks_is_reported() {
    let mut bytes = ha001();
    bytes[35] = 0x12; // magnetometer enabled, gyro ±2000 °/s
    let (samples, warnings) = read(bytes).unwrap();
    assert_eq!(samples.len(), 13_759);
    let w = warnings.iter().find(|w| w.kind == "header").expect("header warning");
    assert!(
        w.message.contains("declares 9 axes but the data sectors carry 6"),
        "{}",
        w.message
    );
}

#[test]
fn empty_file_is_a_clear_error() {
    let e = error_text(read(Vec::new()).unwrap_err());
    assert!(e.contains("empty file"), "{e}");
    let Err(e) = open_reader(Cursor::new(Vec::<u8>::new()), "empty.cwa", None) else {
        panic!("an empty input must not open");
    };
    let e = error_text(e);
    assert!(e.contains("empty.cwa") && e.contains("empty file"), "{e}");
}

#[test]
fn trailing_blank_sectors_are_noted_not_data() {
    let mut bytes = ha001();
    bytes.extend(std::iter::repeat_n(0xffu8, 3 * SECTOR_LEN));
    let (samples, warnings) = read(bytes).unwrap();
    assert_eq!(samples.len(), 13_759);
    let w = warnings.iter().find(|w| w.kind == "trailing_blank_sectors").unwrap();
    assert!(w.message.starts_with("3 blank sectors"), "{}", w.message);
    assert!(!warnings.iter().any(|w| w.kind == "corrupt_sector"));
}

#[test]
fn small_blocks_give_the_same_samples() {
    let full = read(ha001()).unwrap().0;
    let mut r = CwaReader::new(Cursor::new(ha001()), "t", CwaOptions::default()).unwrap();
    let mut out = Vec::new();
    loop {
        let n = r.read_block(&mut out, 7).unwrap();
        assert!(n <= 7);
        if n == 0 {
            break;
        }
    }
    assert_eq!(out, full);
}

/// The writer and the reader agree: exact counts back, times within one sample period of the
/// ideal clock (the converter rule ignores the sub-second fraction).
#[test]
fn writer_round_trip_ax6_and_ax3() {
    let start = jiff::civil::date(2024, 2, 29).at(23, 59, 58, 0);
    for cfg in [
        CwaWriterConfig::ax6_100hz(start),
        CwaWriterConfig::ax3_packed_100hz(start),
    ] {
        let mut w = CwaWriter::new(Vec::new(), cfg.clone()).unwrap();
        let n = 1000;
        let counts: Vec<[i16; 9]> = (0..n)
            .map(|i| {
                let v = |k: i32| ((i * 37 + k * 101) % 1000 - 500) as i16;
                [v(0), v(1), v(2), v(3), v(4), v(5), 0, 0, 0]
            })
            .collect();
        for c in &counts {
            w.push(*c).unwrap();
        }
        let bytes = w.finish().unwrap();
        let mut r = CwaReader::new(Cursor::new(bytes), "w.cwa", CwaOptions::default()).unwrap();
        let samples = read_all(&mut r).unwrap();
        assert_eq!(samples.len(), n as usize);
        assert!(
            r.meta()
                .start_time
                .as_deref()
                .unwrap()
                .starts_with("2024-02-29T23:59:58")
        );
        for (i, (s, c)) in samples.iter().zip(&counts).enumerate() {
            let ideal = i as f64 * PERIOD_S;
            assert!(
                (s.t_s - ideal).abs() <= PERIOD_S + 1e-9,
                "sample {i}: {} vs {ideal}",
                s.t_s
            );
            if cfg.gyro_code != 0 {
                assert_eq!(s.gyr_dps[0], f64::from(c[0]) * 2000.0 / 32768.0);
                assert_eq!(s.acc_g[2], f64::from(c[5]) / 4096.0);
            } else {
                // Packed: 10 bits, low bits dropped above ±511.
                let e = (0..=3)
                    .find(|&e| c[..3].iter().all(|&v| (-512..=511).contains(&(i32::from(v) >> e))))
                    .unwrap();
                assert_eq!(s.acc_g[1], f64::from((i32::from(c[1]) >> e) << e) / 256.0);
            }
        }
    }
}
