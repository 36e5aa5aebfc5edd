//! The simulated validation campaign on a reduced scale (3 subjects, 3 modules): the paper's
//! qualitative findings must hold, and the product's MARG and IMU must stay within the bounds
//! measured for this configuration (docs/validation.md gives the full campaign's figures).

use rotometer_core::counter::LEVELS_DEG;
use rotometer_core::validation::campaign::{self, CampaignConfig, TRUTH};

#[test]
fn reduced_campaign_reproduces_the_papers_findings() {
    let config = CampaignConfig {
        subjects: 3,
        seed: 1,
        sensors: 3,
        ..CampaignConfig::default()
    };
    let r = campaign::run(&config, &mut |_| {}).unwrap();
    let t = &r.validation.table;
    assert_eq!(t.recordings, 3);
    let total = |m: &str, l: u32| t.cell(m, l).unwrap().total.mean_pct.unwrap();
    for l in LEVELS_DEG {
        let (marg, imu, mag, raw) = (total("marg", l), total("imu", l), total("mag", l), total("raw", l));
        eprintln!(
            "{l}°: MARG {marg:.2} IMU {imu:.2} MAG {mag:.2} RAW {raw:.2} truth {:.2}",
            total(TRUTH, l)
        );
        // MAG and RAW clearly worse than MARG and IMU.
        assert!(mag > marg.max(imu) + 5.0, "{l}°: MAG {mag} vs MARG {marg} / IMU {imu}");
        assert!(raw > marg.max(imu) + 5.0, "{l}°: RAW {raw} vs MARG {marg} / IMU {imu}");
        // MARG and IMU are about as good as the true heading itself.
        let truth = total(TRUTH, l);
        assert!((marg - truth).abs() <= 3.0, "{l}°: MARG {marg} vs truth {truth}");
        assert!((imu - truth).abs() <= 3.0, "{l}°: IMU {imu} vs truth {truth}");
    }
    // The aim: below the paper's MARG and IMU columns at every level (with the
    // turn-rate alignment; aligning heading values put 180° and 270° above the paper's).
    for c in r
        .comparison
        .iter()
        .filter(|c| matches!(c.method.name(), "marg" | "imu"))
    {
        let p = c.product_mean_pct.unwrap();
        assert!(
            p < c.paper_pct,
            "{}° {}: {p:.2} % vs the paper's {:.2} %",
            c.level_deg,
            c.method.name(),
            c.paper_pct
        );
    }
    let a = r.agreement.as_ref().unwrap();
    assert_eq!(a.sensors, 3);
    for m in &a.methods {
        eprintln!("agreement {}: end span {:.2}°", m.method, m.final_span_deg);
        assert_eq!(m.final_heading_change_deg.len(), 3);
        assert!(m.final_span_deg.is_finite());
    }
    // MARG modules agree within the paper's order of magnitude (7.3° after 15 min).
    let marg = a.methods.iter().find(|m| m.method.name() == "marg").unwrap();
    assert!(marg.final_span_deg < 15.0, "{}", marg.final_span_deg);
}
