//! Every annotated real recording in `../shared/data`, analysed by the whole pipeline, for the
//! walking tests and `examples/walking_eval.rs` (included with `#[path]`).

#![allow(dead_code)]

use rotometer_core::ambulation::AmbulationParams;
use rotometer_core::ambulation::evaluation::WalkingReference;
use rotometer_core::formats::mapped_csv::Mapping;
use rotometer_core::orientation::Method;
use rotometer_core::pipeline::{AnalysisConfig, NoObserver, analyze};
use rotometer_core::report::AnalysisReport;
use std::path::PathBuf;

/// `../shared/data` relative to the workspace root.
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data")
}

/// One annotated recording: its file, reference file and the group it is reported in.
#[derive(Debug, Clone, Copy)]
pub struct Annotated {
    pub name: &'static str,
    pub group: &'static str,
    /// Relative to the data directory.
    pub file: &'static str,
    pub reference: &'static str,
    /// A foreign-CSV mapping (relative to the repository's docs/mappings), if needed.
    pub mapping: Option<&'static str>,
}

/// The lower-back recordings with INDIP and Stereophoto references (the AX6 copy of HA_001
/// Test 11 is scored against the same reference).
pub const ANNOTATED: [Annotated; 8] = [
    Annotated {
        name: "HA_001_Test11_Trial1",
        group: "HA_001",
        file: "mobilised-lab-ha001/HA_001_Test11_Trial1.csv",
        reference: "mobilised-lab-ha001/HA_001_Test11_Trial1.ref.json",
        mapping: None,
    },
    Annotated {
        name: "HA_001_Test5_Trial1",
        group: "HA_001",
        file: "mobilised-lab-ha001/HA_001_Test5_Trial1.csv",
        reference: "mobilised-lab-ha001/HA_001_Test5_Trial1.ref.json",
        mapping: None,
    },
    Annotated {
        name: "HA_001_Test5_Trial2",
        group: "HA_001",
        file: "mobilised-lab-ha001/HA_001_Test5_Trial2.csv",
        reference: "mobilised-lab-ha001/HA_001_Test5_Trial2.ref.json",
        mapping: None,
    },
    Annotated {
        name: "HA_002_Test11_Trial1",
        group: "HA_002",
        file: "mobilised-lab-ha002/HA_002_Test11_Trial1.csv",
        reference: "mobilised-lab-ha002/HA_002_Test11_Trial1.ref.json",
        mapping: None,
    },
    Annotated {
        name: "HA_002_Test5_Trial1",
        group: "HA_002",
        file: "mobilised-lab-ha002/HA_002_Test5_Trial1.csv",
        reference: "mobilised-lab-ha002/HA_002_Test5_Trial1.ref.json",
        mapping: None,
    },
    Annotated {
        name: "HA_002_Test5_Trial2",
        group: "HA_002",
        file: "mobilised-lab-ha002/HA_002_Test5_Trial2.csv",
        reference: "mobilised-lab-ha002/HA_002_Test5_Trial2.ref.json",
        mapping: None,
    },
    Annotated {
        name: "HA_001_Test11.ax6.cwa",
        group: "AX6",
        file: "axivity/HA_001_Test11_Trial1.ax6.cwa",
        reference: "mobilised-lab-ha001/HA_001_Test11_Trial1.ref.json",
        mapping: None,
    },
    Annotated {
        name: "HA_001_Test11.ax6.cwa-convert.csv",
        group: "AX6",
        file: "axivity/HA_001_Test11_Trial1.ax6.cwa-convert.csv",
        reference: "mobilised-lab-ha001/HA_001_Test11_Trial1.ref.json",
        mapping: Some("cwa-convert-ax6.json"),
    },
];

/// The analysis configuration of the evaluation: IMU (the AX6 has no magnetometer, and the
/// MoveMonitor's is uncalibrated), everything else the defaults, the given walking parameters.
pub fn config(params: &AmbulationParams) -> AnalysisConfig {
    AnalysisConfig {
        method: Some(Method::Imu),
        ambulation_params: params.clone(),
        ..AnalysisConfig::default()
    }
}

pub fn mapping(name: &str) -> Mapping {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../docs/mappings")
        .join(name);
    Mapping::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs the pipeline on a shared file.
pub fn analyse(file: &str, mapping_name: Option<&str>, config: &AnalysisConfig) -> AnalysisReport {
    let path = data_dir().join(file);
    let m = mapping_name.map(mapping);
    let mut src = rotometer_core::formats::open_path(&path, m.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    analyze(&mut *src, config, &mut NoObserver).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The reference of an annotated recording for one standard (`None`: INDIP).
pub fn reference(a: &Annotated, standard: Option<&str>) -> WalkingReference {
    let path = data_dir().join(a.reference);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    WalkingReference::from_json(&text, standard).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
