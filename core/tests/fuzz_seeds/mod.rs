//! Seed inputs of the fuzz targets (`fuzz/`), generated deterministically; shared by the
//! regression test and `examples/fuzz_seeds.rs` (which writes them into `fuzz/corpus/`).
#![allow(dead_code)]

use rotometer_core::formats::cwa::sector::SECTOR_LEN;
use rotometer_core::formats::cwa::writer::{CwaWriter, CwaWriterConfig, fix_checksum};
use std::io::Write;

fn cwa(cfg: CwaWriterConfig, n: usize) -> Vec<u8> {
    let mut w = CwaWriter::new(Vec::new(), cfg).unwrap();
    for i in 0..n {
        let v = |k: usize| (((i * 31 + k * 17) % 600) as i32 - 300) as i16;
        w.push([v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7), v(8)]).unwrap();
    }
    w.finish().unwrap()
}

/// Small CWA files: AX6, AX3 packed, 9-axis, and damaged variants.
pub fn cwa_seeds() -> Vec<(String, Vec<u8>)> {
    let start = jiff::civil::date(2023, 12, 31).at(23, 59, 59, 0);
    let ax6 = cwa(CwaWriterConfig::ax6_100hz(start), 130);
    let ax3 = cwa(CwaWriterConfig::ax3_packed_100hz(start), 250);
    let mut nine = CwaWriterConfig::ax6_100hz(start);
    nine.layout = rotometer_core::formats::cwa::sector::Layout::Unpacked { axes: 9 };
    nine.sensor_config = 0x12;
    let nine = cwa(nine, 60);
    let mut v = vec![
        ("ax6.cwa".to_string(), ax6.clone()),
        ("ax3-packed.cwa".to_string(), ax3.clone()),
        ("ax6-9axis.cwa".to_string(), nine),
    ];
    let mut truncated = ax6.clone();
    truncated.truncate(ax6.len() - 100);
    v.push(("ax6-truncated.cwa".into(), truncated));
    let mut flipped = ax3.clone();
    flipped[1024 + 512 + 77] ^= 0x40;
    v.push(("ax3-flipped.cwa".into(), flipped));
    let mut bad_layout = ax6.clone();
    let s: &mut [u8; SECTOR_LEN] = (&mut bad_layout[1024..1024 + SECTOR_LEN]).try_into().unwrap();
    s[25] = 0x92;
    fix_checksum(s);
    v.push(("ax6-9axes-claimed.cwa".into(), bad_layout));
    let mut gap = ax6;
    gap.drain(1024 + SECTOR_LEN..1024 + 2 * SECTOR_LEN);
    v.push(("ax6-gap.cwa".into(), gap));
    v.push(("header-only.cwa".into(), ax3[..1024].to_vec()));
    v
}

fn gz(data: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(data).unwrap();
    e.finish().unwrap()
}

/// Small CSV inputs: canonical (with comments, magnetometer, gzip), the fuzz mapping's layout,
/// and broken ones.
pub fn csv_seeds() -> Vec<(String, Vec<u8>)> {
    let canonical = "# start_time: 2024-01-01T00:00:00\n\
        t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps\n\
        0,0,0,1,0.5,-0.5,10\n0.01,0,0.01,1,0.5,-0.5,12\n0.02,0,0,0.99,0.4,-0.5,15\n";
    let with_mag = "t_s,acc_x_g,acc_y_g,acc_z_g,gyr_x_dps,gyr_y_dps,gyr_z_dps,mag_x_ut,mag_y_ut,mag_z_ut\r\n\
        0.00,0.98,-0.05,-0.01,-2.3,2.9,-0.9,-1.7,-15.0,-17.5\r\n0.01,0.98,-0.04,-0.01,-1.9,2.6,-0.8,-1.7,-15.0,-17.5\r\n";
    let mapped = "sep=;\ntime;ax;ay;az;gx;gy;gz;mx;my;mz\ns;m/s^2;m/s^2;m/s^2;rad/s;rad/s;rad/s;mG;mG;mG\n\
        2024-05-01T10:00:00.000Z;0;0;9.81;0.1;0;0;200;10;-400\n\
        2024-05-01T10:00:00.010Z;0;0.1;9.80;0.1;0;0;200;10;-400\n# comment\n\
        2024-05-01T10:00:00.020Z;0;0;9.79;0.1;0;0;200;10;-400\n";
    vec![
        ("canonical.csv".into(), canonical.as_bytes().to_vec()),
        ("canonical-mag.csv".into(), with_mag.as_bytes().to_vec()),
        ("canonical.csv.gz".into(), gz(canonical.as_bytes())),
        ("mapped.csv".into(), mapped.as_bytes().to_vec()),
        (
            "backwards.csv".into(),
            canonical.replace("0.02,", "0.005,").into_bytes(),
        ),
        (
            "ragged.csv".into(),
            canonical.replace("0.01,0,0.01,1,0.5,-0.5,12", "0.01,0,").into_bytes(),
        ),
    ]
}
