//! Physical units a mapping can declare, and their conversion to the core's units
//! (g, °/s, µT).

use crate::sample::STANDARD_GRAVITY_MS2;
use serde::{Deserialize, Serialize};

/// Accelerometer units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AccUnit {
    #[serde(rename = "g")]
    G,
    #[serde(rename = "m/s^2", alias = "m/s2", alias = "m/s²", alias = "mps2", alias = "m/(s^2)")]
    MetrePerSecond2,
}

/// Gyroscope units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GyrUnit {
    #[serde(rename = "deg/s", alias = "dps", alias = "°/s")]
    DegPerSecond,
    #[serde(rename = "rad/s")]
    RadPerSecond,
}

/// Magnetometer units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MagUnit {
    #[serde(rename = "uT", alias = "µT", alias = "microtesla")]
    MicroTesla,
    #[serde(rename = "mG", alias = "mgauss", alias = "milligauss")]
    MilliGauss,
    #[serde(rename = "gauss", alias = "G", alias = "Ga")]
    Gauss,
}

impl AccUnit {
    /// Factor from this unit to g.
    pub fn to_g(self) -> f64 {
        match self {
            AccUnit::G => 1.0,
            AccUnit::MetrePerSecond2 => 1.0 / STANDARD_GRAVITY_MS2,
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            AccUnit::G => "g",
            AccUnit::MetrePerSecond2 => "m/s^2",
        }
    }
}

impl GyrUnit {
    /// Factor from this unit to °/s.
    pub fn to_dps(self) -> f64 {
        match self {
            GyrUnit::DegPerSecond => 1.0,
            GyrUnit::RadPerSecond => 180.0 / std::f64::consts::PI,
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            GyrUnit::DegPerSecond => "deg/s",
            GyrUnit::RadPerSecond => "rad/s",
        }
    }
}

impl MagUnit {
    /// Factor from this unit to µT (1 gauss = 100 µT, 1 mG = 0.1 µT).
    pub fn to_ut(self) -> f64 {
        match self {
            MagUnit::MicroTesla => 1.0,
            MagUnit::MilliGauss => 0.1,
            MagUnit::Gauss => 100.0,
        }
    }
    pub fn label(self) -> &'static str {
        match self {
            MagUnit::MicroTesla => "uT",
            MagUnit::MilliGauss => "mG",
            MagUnit::Gauss => "gauss",
        }
    }
}

/// A unit as a file's units row writes it, reduced to one spelling per unit; `None` when the
/// text is no unit this reader knows (e.g. Shimmer's `local_flux`, or `no_units`).
pub fn normalise_unit_text(text: &str) -> Option<&'static str> {
    let t = bare(text);
    // Case matters for exactly one pair: mG (milligauss) and mg (milli-g, not supported).
    if t == "mG" {
        return Some("mG");
    }
    if t == "mg" {
        return Some("mg");
    }
    let t = t.to_lowercase();
    Some(match t.as_str() {
        "g" => "g",
        "m/s^2" | "m/s2" | "m/s²" | "m/(s^2)" | "ms^-2" | "m·s⁻²" | "mps2" => "m/s^2",
        "deg/s" | "dps" | "°/s" | "degrees/s" | "deg/sec" => "deg/s",
        "rad/s" | "rads^-1" | "rad/sec" => "rad/s",
        "ut" | "µt" | "μt" | "microtesla" => "uT",
        "mgauss" | "milligauss" | "mga" => "mG",
        "gauss" | "ga" => "gauss",
        _ => return None,
    })
}

/// [`normalise_unit_text`] for a magnetometer column, where `G` is the gauss (as in "G", "[G]")
/// and not the acceleration of gravity, which no magnetometer reports.
pub fn normalise_mag_unit_text(text: &str) -> Option<&'static str> {
    if bare(text) == "G" {
        return Some("gauss");
    }
    normalise_unit_text(text)
}

/// The unit text without enclosing brackets (as in "[g]" or "(deg/s)") and without blanks.
fn bare(text: &str) -> String {
    let mut t = text.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let Some(inner) = t.strip_prefix(open).and_then(|x| x.strip_suffix(close)) {
            t = inner;
        }
    }
    t.chars().filter(|c| !c.is_whitespace()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions() {
        assert!((AccUnit::MetrePerSecond2.to_g() * 9.80665 - 1.0).abs() < 1e-15);
        assert!((GyrUnit::RadPerSecond.to_dps() - 57.295_779_513_082_32).abs() < 1e-12);
        assert_eq!(MagUnit::Gauss.to_ut(), 100.0);
        assert_eq!(MagUnit::MilliGauss.to_ut(), 0.1);
    }

    #[test]
    fn unit_text() {
        assert_eq!(normalise_unit_text("m/(s^2)"), Some("m/s^2"));
        assert_eq!(normalise_unit_text(" [deg/s] "), Some("deg/s"));
        assert_eq!(normalise_unit_text("mG"), Some("mG"));
        assert_eq!(normalise_unit_text("mg"), Some("mg"));
        assert_eq!(normalise_unit_text("local_flux"), None);
        // "G" is g for an accelerometer and gauss for a magnetometer (a
        // magnetometer's "G" was read as g and the file refused).
        assert_eq!(normalise_unit_text("G"), Some("g"));
        assert_eq!(normalise_mag_unit_text("G"), Some("gauss"));
        assert_eq!(normalise_mag_unit_text(" [G] "), Some("gauss"));
        assert_eq!(normalise_mag_unit_text("mG"), Some("mG"));
        assert_eq!(normalise_mag_unit_text("uT"), Some("uT"));
        assert_eq!(
            normalise_mag_unit_text("g"),
            Some("g"),
            "lower-case g stays g: a mismatch"
        );
        let u: AccUnit = serde_json::from_str("\"m/s2\"").unwrap();
        assert_eq!(u, AccUnit::MetrePerSecond2);
    }
}
