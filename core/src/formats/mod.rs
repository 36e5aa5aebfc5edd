//! Recording formats: canonical CSV (here), and (formats issue) Axivity CWA, mapped CSV,
//! compressed input and detection by content.

pub mod canonical_csv;

pub use canonical_csv::CanonicalCsvReader;
