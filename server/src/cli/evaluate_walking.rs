//! `rotometer evaluate-walking`: how the walking segments of an analysis agree with annotated
//! reference walking bouts (and turns), for anyone's own annotated data.

use super::analyze;
use anyhow::Context;
use rotometer_core::ambulation::evaluation::WalkingReference;
use rotometer_core::ambulation::evaluation::report::{EvaluationOptions, WalkingEvaluation, evaluate_report};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `rotometer evaluate-walking`: the analysis flags of `analyze`, and the reference.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Reference JSON: `{"walking_bouts": [[start_s, end_s], ...], "turns": [{"start": s,
    /// "end": s, "angle_deg": a}, ...]}` (turns optional, positive = left; seconds from the
    /// recording's first sample), or the Mobilise-D layout `{"standards": {"INDIP":
    /// {"walking_bouts": ...}, ...}}`.
    #[arg(long, value_name = "REF.json")]
    pub reference: PathBuf,
    /// Which of the reference's `standards` to score against (default INDIP, else the first).
    #[arg(long)]
    pub standard: Option<String>,
    /// Smallest intersection over union of a matched bout pair.
    #[arg(long, default_value_t = 0.5)]
    pub min_iou: f64,
    /// Time farther than this from every reference bout counts as not walking, s.
    #[arg(long, default_value_t = 3.0)]
    pub margin_s: f64,
    #[command(flatten)]
    pub analysis: analyze::Args,
}

/// What `--json` prints.
#[derive(Debug, serde::Serialize)]
struct Output<'a> {
    recording: String,
    reference: String,
    evaluation: &'a WalkingEvaluation,
    counts: &'a std::collections::BTreeMap<String, rotometer_core::report::LevelCounts>,
    ambulation_params: Option<&'a rotometer_core::ambulation::AmbulationParams>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.min_iou.is_finite() && args.min_iou > 0.0 && args.min_iou <= 1.0) {
        anyhow::bail!("--min-iou must be in (0, 1], got {}", args.min_iou);
    }
    if !(args.margin_s.is_finite() && args.margin_s >= 0.0) {
        anyhow::bail!(
            "--margin-s must be a non-negative number of seconds, got {}",
            args.margin_s
        );
    }
    let text = std::fs::read_to_string(&args.reference)
        .with_context(|| format!("cannot read {}", args.reference.display()))?;
    let reference = WalkingReference::from_json(&text, args.standard.as_deref())
        .with_context(|| format!("{}: not a usable walking reference", args.reference.display()))?;
    let report = analyze::report(&args.analysis)?;
    let options = EvaluationOptions {
        min_iou: args.min_iou,
        non_walking_margin_s: args.margin_s,
        ..EvaluationOptions::default()
    };
    let e = evaluate_report(&report, &reference, options);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    if args.analysis.json {
        let doc = Output {
            recording: args.analysis.file.display().to_string(),
            reference: args.reference.display().to_string(),
            evaluation: &e,
            counts: &report.counts,
            ambulation_params: report.ambulation.as_ref().map(|a| &a.params),
        };
        serde_json::to_writer_pretty(&mut out, &doc)?;
        writeln!(out)?;
    } else {
        write_table(&mut out, &args, &e)?;
    }
    out.flush()?;
    Ok(())
}

fn span((a, b): (f64, f64)) -> String {
    format!("{a:8.2} – {b:8.2} s")
}

fn write_table(out: &mut impl Write, args: &Args, e: &WalkingEvaluation) -> std::io::Result<()> {
    writeln!(
        out,
        "{} against {}{}",
        args.analysis.file.display(),
        args.reference.display(),
        e.standard.as_deref().map(|s| format!(" ({s})")).unwrap_or_default()
    )?;
    writeln!(
        out,
        "walking: reference {:.1} s, detected {:.1} s in {} segment(s), of {:.1} s recorded",
        e.reference_walking_s,
        e.detected_walking_s,
        e.detected_segments.len(),
        e.duration_s
    )?;
    let s = &e.sample_wise;
    writeln!(
        out,
        "sample-wise: precision {:.3}  recall {:.3}  F1 {:.3}  (both {:.1} s, detected only {:.1} s, reference only {:.1} s)",
        s.precision, s.recall, s.f1, s.tp_s, s.fp_s, s.fn_s
    )?;
    let b = &e.bouts;
    writeln!(
        out,
        "bouts (IoU ≥ {}): {} matched, {} detected without a reference bout, {} reference bout(s) missed; precision {:.3} recall {:.3} F1 {:.3}",
        b.min_iou,
        b.matched.len(),
        b.false_positive.len(),
        b.missed.len(),
        b.precision,
        b.recall,
        b.f1
    )?;
    for m in &b.matched {
        writeln!(
            out,
            "  matched   {}  ↔  reference {}  IoU {:.2}",
            span(m.detected),
            span(m.reference),
            m.iou
        )?;
    }
    for &d in &b.false_positive {
        writeln!(out, "  detected  {}  (no reference bout)", span(d))?;
    }
    for &r in &b.missed {
        writeln!(out, "  missed    reference {}", span(r))?;
    }
    let n = &e.non_walking;
    writeln!(
        out,
        "not walking (farther than {} s from every reference bout): {:.1} s, of which {:.1} s detected as walking ({:.2} s/min)",
        e.options.non_walking_margin_s, n.reference_s, n.detected_s, n.detected_s_per_min
    )?;
    if let Some(t) = &e.turns {
        writeln!(
            out,
            "turns ≥ {}°: {} of {} got a 90° event of their direction ({:.2}); 90° events in the reference's bouts: {} of {} match a turn ({:.2})",
            e.options.turn_min_angle_deg,
            t.found,
            t.reference,
            t.found_share(),
            t.true_events,
            t.events,
            t.precision()
        )?;
    }
    Ok(())
}
