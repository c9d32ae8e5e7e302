//! The terminal's text of a run and of Table I.

use super::{RunResult, TableRow};

/// Formats Table I for the terminal: one column per controller, then the
/// paper's PD and tacit columns.
pub fn format_table1(rows: &[TableRow]) -> String {
    let cell = |v: Option<f64>| {
        v.map(|x| format!("{x:>9.2}"))
            .unwrap_or(format!("{:>9}", "-"))
    };
    let mut s = format!("{:>8}", "time (s)");
    for (law, _) in rows.first().map_or(&[][..], |r| &r.energies[..]) {
        s += &format!(" {:>9}", format!("{} (J)", law.label()));
    }
    s += &format!(" {:>9} {:>9}\n", "paper PD", "paper tac");
    for r in rows {
        s += &format!("{:>8}", r.time_s);
        for (_, e) in &r.energies {
            s += &format!(" {}", cell(*e));
        }
        s += &format!(" {} {}\n", cell(r.paper_pd_j), cell(r.paper_tacit_j));
    }
    s
}

/// Formats the per-cycle metrics of one run for the terminal.
pub fn format_cycles(result: &RunResult) -> String {
    let mut s = format!(
        "{:>6} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
        "t (s)", "E (J)", "W_abs (J)", "W_pos (J)", "RMS (m)", "dy p2p (m)", "tau1 p2p"
    );
    for c in &result.cycles {
        let [t, e, w_abs, w_pos, rms, dy, tau1] = c.reported();
        s += &format!(
            "{t:>6} {e:>10.3} {w_abs:>10.4} {w_pos:>10.4} {rms:>10.5} {dy:>10.4} {tau1:>10.4}\n"
        );
    }
    s
}

/// The one-line summary of a run's last cycle, or `None` without a complete
/// cycle.
pub fn last_cycle_line(r: &RunResult) -> Option<String> {
    r.last_cycle().map(|c| {
        format!(
            "last cycle [{:.0}, {:.0}) s: energy {:.3} J, RMS tracking error {:.4} m, \
             vertical displacement {:.4} m, shoulder torque p2p {:.4} N m",
            c.t_start,
            c.t_end,
            c.energy_j,
            c.rms_error_m,
            c.vertical_displacement_m,
            c.shoulder_torque_p2p_nm
        )
    })
}

/// The engine as printed: "ode", or "rigid (sie)" with the rigid engine's
/// integrator.
pub fn engine_label(
    engine: crate::sim::engine::EngineKind,
    config: &crate::config::Config,
) -> String {
    use crate::sim::engine::EngineKind;
    match engine {
        EngineKind::Ode => engine.to_string(),
        EngineKind::Rigid => format!("{engine} ({})", config.sim.integrator),
    }
}
