//! One file per subcommand: its arguments (`Args`) and `run`.

pub mod analyze;
pub mod backup;
pub mod bench;
pub mod calibrate;
pub mod convert;
pub mod evaluate_walking;
pub mod healthcheck;
pub mod info;
pub mod input;
pub mod serve;
pub mod simulate;
pub mod token;
pub mod validate;
