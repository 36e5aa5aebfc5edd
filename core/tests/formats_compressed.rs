//! Compressed input (gzip, zstd), detection by content, and the compression-bomb guard.

mod common;

use common::shared_data;
use rotometer_core::formats::{DecompressionLimits, OpenOptions, open_path, open_reader, open_reader_with};
use rotometer_core::recording::Format;
use rotometer_core::source::read_all;
use std::io::{Cursor, Write};

fn gzip(data: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(data).unwrap();
    e.finish().unwrap()
}

#[test]
fn gzip_and_zstd_cwa_decode_like_the_raw_file() {
    let path = shared_data("axivity/HA_001_Test11_Trial1.ax6.cwa");
    let raw = std::fs::read(&path).unwrap();
    let mut plain = open_path(&path, None).unwrap();
    assert_eq!(plain.meta().format, Some(Format::Cwa));
    let expected = read_all(&mut plain).unwrap();
    assert_eq!(plain.progress(), Some(1.0));
    for (kind, bytes) in [("gzip", gzip(&raw)), ("zstd", zstd::encode_all(&raw[..], 3).unwrap())] {
        // The name says nothing: detection is by content.
        let mut src = open_reader(Cursor::new(bytes), "upload.bin", None).unwrap();
        assert_eq!(src.meta().format, Some(Format::Cwa), "{kind}");
        assert_eq!(
            src.meta().annotations.get("input.compression").map(String::as_str),
            Some(kind)
        );
        assert_eq!(read_all(&mut src).unwrap(), expected, "{kind}");
    }
}

#[test]
fn gzip_canonical_csv() {
    let path = shared_data("mobilised-lab-ha001/HA_001_Test5_Trial1.csv");
    let raw = std::fs::read(&path).unwrap();
    let mut src = open_reader(Cursor::new(gzip(&raw)), "t5.csv.gz", None).unwrap();
    assert_eq!(src.meta().format, Some(Format::CanonicalCsv));
    let n = read_all(&mut src).unwrap().len();
    assert_eq!(n, raw.iter().filter(|&&b| b == b'\n').count() - 1);
}

/// A 2 GiB-of-zeros style bomb behind a valid CWA header: refused once the ratio guard sees
/// more than 64 MiB come out of a few hundred kilobytes, with default limits.
#[test]
fn gzip_bomb_is_refused_with_a_clear_error() {
    let header = std::fs::read(shared_data("axivity/HA_001_Test11_Trial1.ax6.cwa")).unwrap()[..1024].to_vec();
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    e.write_all(&header).unwrap();
    let zeros = vec![0xffu8; 1 << 20];
    for _ in 0..80 {
        e.write_all(&zeros).unwrap();
    }
    let bomb = e.finish().unwrap();
    assert!(bomb.len() < 200_000, "bomb is {} bytes", bomb.len());
    let err = match open_reader(Cursor::new(bomb), "bomb.cwa.gz", None) {
        Ok(mut s) => read_all(&mut s).unwrap_err(),
        Err(e) => e,
    }
    .to_string();
    assert!(err.contains("bomb.cwa.gz"), "{err}");
    assert!(err.contains("compression bomb"), "{err}");
    assert!(err.contains("250× its compressed size"), "{err}");
}

#[test]
fn decompressed_size_limit_is_enforced() {
    let raw = std::fs::read(shared_data("axivity/skdh-ax6-sample.cwa")).unwrap();
    let options = OpenOptions {
        decompression: DecompressionLimits {
            max_bytes: 100_000,
            ..DecompressionLimits::default()
        },
        ..OpenOptions::default()
    };
    let err = match open_reader_with(Cursor::new(gzip(&raw)), "big.gz", None, &options) {
        Ok(mut s) => read_all(&mut s).unwrap_err(),
        Err(e) => e,
    }
    .to_string();
    assert!(err.contains("beyond the limit of 100000 bytes"), "{err}");
}

#[test]
fn corrupt_gzip_and_unknown_content_are_errors() {
    let mut gz = gzip(b"t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n0,0,0,1,0,0,0\n");
    let n = gz.len();
    gz[n / 2] ^= 0xff;
    gz[n / 2 + 1] ^= 0xff;
    let err = match open_reader(Cursor::new(gz), "broken.gz", None) {
        Ok(mut s) => read_all(&mut s).map(|_| ()).unwrap_err(),
        Err(e) => e,
    }
    .to_string();
    assert!(err.starts_with("broken.gz"), "{err}");
    // A gzip cut short says so (was only the decoder's "incomplete deflate stream").
    let text: String = (0..2_000)
        .map(|i| format!("{},0,0,1,0,0,0\n", i as f64 / 100.0))
        .collect();
    let mut cut = gzip(format!("t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n{text}").as_bytes());
    cut.truncate(cut.len() / 2);
    let err = match open_reader(Cursor::new(cut), "cut.csv.gz", None) {
        Ok(mut s) => read_all(&mut s).map(|_| ()).unwrap_err(),
        Err(e) => e,
    }
    .to_string();
    assert!(
        err.contains("end early or are damaged") && err.contains("truncated"),
        "{err}"
    );
    let Err(err) = open_reader(Cursor::new(vec![0u8, 1, 2, 3, 0xfe]), "blob", None) else {
        panic!("binary junk must not open")
    };
    assert!(
        err.to_string()
            .contains("unrecognised content (starts with bytes 00 01 02 03 fe)"),
        "{err}"
    );
    let Err(err) = open_reader(Cursor::new(gzip(&gzip(b"x"))), "twice.gz", None) else {
        panic!("double compression must not open")
    };
    assert!(err.to_string().contains("compressed twice"), "{err}");
}
