//! The replication's reports from a short run: every file, and the claims' numbers the bits of the running metrics.

use super::figures::Colormap;
use super::provenance::Provenance;
use super::*;
use crate::analysis::{judge_lineup, Verdict};
use crate::config::laws::{Law, Lineup};
use crate::config::Config;
use crate::experiment;
use crate::sim::engine::EngineKind;
use crate::sim::series::Series;

/// The whole replicate pipeline on a short run (8 s): the series are
/// read back, the claims' energies equal the running metrics', and
/// every output appears.
#[test]
fn replication_outputs_from_a_short_run() {
    let dir = tempfile::tempdir().unwrap();
    let config = Config::load(None, &["sim.duration=8.0".to_string()]).unwrap();
    let mut results = Vec::new();
    for kind in [Law::PD, Law::TACIT] {
        let csv = dir.path().join(format!("{}.csv", kind.name()));
        let run = config.for_run(kind, EngineKind::Ode);
        let options = experiment::RunOptions::new().write_series(Some(&csv));
        results.push(experiment::run(&run, options).unwrap());
    }
    let rows = experiment::table1(&config, &results[0], &results[1]);
    let pd = Series::read(&dir.path().join("pd.csv")).unwrap();
    let tacit = Series::read(&dir.path().join("tacit.csv")).unwrap();
    let lineup = Lineup::paper();
    let judged = judge_lineup(&lineup, &[&pd, &tacit], &config);
    assert_eq!(judged[0].claims.len(), 7);
    // The window ending at 10 s is past the run: C6 is not measured.
    assert_eq!(judged[0].claims[5].verdict, Verdict::NotMeasured);
    let provenance = Provenance::current().unwrap();
    let report = ReplicationReport {
        config: &config,
        lineup: &lineup,
        series: vec![&pd, &tacit],
        table: &rows,
        judged: &judged,
        verdict: &[],
        assessment: None,
        provenance: &provenance,
    };
    write_replication(dir.path(), &report).unwrap();
    for name in [
        "claims.json",
        "claims.md",
        "report.md",
        "fig3_path.png",
        "fig4_phase.svg",
        "fig5_torque_phase.png",
        "fig6_shoulder_torque.svg",
        "fig_energy.png",
        "verdict.md",
    ] {
        assert!(dir.path().join(name).exists(), "{name}");
    }
    let text = std::fs::read_to_string(dir.path().join("claims.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    for (k, r) in [("pd", &results[0]), ("tacit", &results[1])] {
        let cycles = json[k]["cycles"].as_array().unwrap();
        assert_eq!(cycles.len(), r.cycles.len());
        // The claim measures replay the series through the running
        // metrics: the same bits, not merely close. (Compared as the
        // printed shortest representation, which is unique to the bits.)
        let printed = |name: &str, x: f64| format!("\"{name}\": {}", serde_json::json!(x));
        for m in &r.cycles {
            for (name, x) in [
                ("energy_j", m.energy_j),
                ("rms_error_m", m.rms_error_m),
                ("t_end", m.t_end),
            ] {
                assert!(
                    text.contains(&printed(name, x)),
                    "{} not in claims.json",
                    printed(name, x)
                );
            }
        }
    }
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("](fig3_path.png)") && report.contains("| C7 |"));
    // reach plot on one of the series.
    let out = dir.path().join("plots");
    std::fs::create_dir(&out).unwrap();
    let csv = dir.path().join("tacit.csv");
    let series = Series::read(&csv).unwrap();
    let files = plot_series(&series, &run_stem(&csv), &out, 2.0, Colormap::Jet).unwrap();
    assert_eq!(files.len(), 8);
    assert!(out.join("tacit_fig4_phase.png").exists());
}
