//! One experiment run end to end: a configuration, a controller and an engine
//! in, the per-cycle metrics (and optionally the time series) out; and the
//! paper's replication, PD beside tacit learning.

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::config::{Config, ControllerKind, PAPER_TABLE1};
use crate::driver::{self, Observer, Sample};
use crate::engine::{Engine, EngineKind, OdeArm, RigidArm, Stepper};
use crate::kinematics::Kinematics;
use crate::metrics::{window_ending_at, CycleMetrics, MetricsRecorder};
use crate::ode::World;
use crate::output::AtomicFile;

/// The time-series CSV header (a contract: see README).
pub const CSV_HEADER: &str =
    "t,x,y,target_x,target_y,theta1,theta2,theta3,omega1,omega2,omega3,tau1,tau2,tau3";

/// The column names of the time series for an arm of `n` joints (for the
/// paper's 3 joints this is exactly [`CSV_HEADER`]).
pub fn csv_header(n: usize) -> String {
    let mut cols = vec!["t", "x", "y", "target_x", "target_y"]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
    for name in ["theta", "omega", "tau"] {
        cols.extend((1..=n).map(|i| format!("{name}{i}")));
    }
    cols.join(",")
}

/// Streams samples to a CSV file, one row per control step.
pub struct CsvSeries {
    file: AtomicFile,
    line: String,
}

impl CsvSeries {
    /// Starts a time series at `path` (written atomically on [`CsvSeries::finish`]).
    pub fn create(path: &Path, joints: usize) -> anyhow::Result<CsvSeries> {
        let mut file = AtomicFile::create(path)?;
        writeln!(file.writer(), "{}", csv_header(joints))?;
        Ok(CsvSeries {
            file,
            line: String::with_capacity(256),
        })
    }

    /// Completes the file.
    pub fn finish(self) -> anyhow::Result<()> {
        self.file.commit()
    }
}

impl Observer for CsvSeries {
    fn observe(&mut self, s: &Sample<'_>) -> anyhow::Result<()> {
        use std::fmt::Write as _;
        self.line.clear();
        // `{}` prints the shortest representation that round-trips exactly,
        // so the CSV holds the simulated values bit for bit.
        let _ = write!(
            self.line,
            "{},{},{},{},{}",
            s.t, s.fingertip[0], s.fingertip[1], s.target[0], s.target[1]
        );
        for v in s.theta.iter().chain(s.omega).chain(s.tau) {
            let _ = write!(self.line, ",{v}");
        }
        self.line.push('\n');
        self.file.writer().write_all(self.line.as_bytes())?;
        Ok(())
    }
}

/// The outcome of one run.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    /// Which controller ran.
    pub controller: ControllerKind,
    /// Which engine ran it.
    pub engine: EngineKind,
    /// Every complete cycle's metrics.
    pub cycles: Vec<CycleMetrics>,
}

impl RunResult {
    /// The last complete cycle.
    pub fn last_cycle(&self) -> Option<&CycleMetrics> {
        self.cycles.last()
    }
}

/// Runs `config` with `controller` on `engine`, streaming the time series to
/// `csv` when given. A divergence is an error naming the step and time.
/// The rigid engine integrates with `config.sim.integrator`.
pub fn run(
    config: &Config,
    controller: ControllerKind,
    engine: EngineKind,
    csv: Option<&Path>,
) -> anyhow::Result<RunResult> {
    config.validate()?;
    let joints = config.arm.segments.len();
    let mut series = csv.map(|p| CsvSeries::create(p, joints)).transpose()?;
    let result = match series.as_mut() {
        Some(s) => run_observed(config, controller, engine, s)?,
        None => run_observed(config, controller, engine, &mut ())?,
    };
    if let Some(s) = series {
        s.finish()?;
    }
    Ok(result)
}

/// Runs `config` with `controller` on `engine`, handing every sample to
/// `observer` as well as to the metrics. The rigid engine integrates with
/// `config.sim.integrator`.
pub fn run_observed<O: Observer + ?Sized>(
    config: &Config,
    controller: ControllerKind,
    engine: EngineKind,
    observer: &mut O,
) -> anyhow::Result<RunResult> {
    config.validate()?;
    let arm = config.arm()?;
    let kin = Kinematics::new(arm.lengths());
    let timing = config.timing();
    let mut ctrl = config.controller(controller);
    let mut metrics = MetricsRecorder::with_capacity(
        config.window_steps(),
        timing.control_period,
        timing.steps() / config.window_steps() + 1,
    );
    let mut drive = |e: &mut dyn Engine| {
        driver::run(
            e,
            &mut ctrl,
            &config.target,
            &kin,
            &timing,
            &mut (&mut metrics, &mut *observer),
        )
    };
    // Quick-step runs take turns process-wide (they share ODE's random
    // generator), so a sweep's results do not depend on its thread count.
    let _quick = (engine == EngineKind::Ode && config.world.stepper == Stepper::Quick)
        .then(crate::ode::quick_step_run);
    match engine {
        EngineKind::Ode => {
            let world = World::new();
            let mut ode_arm = OdeArm::new(&world, &arm, &config.ode_settings())?;
            drive(&mut ode_arm)?;
        }
        EngineKind::Rigid => {
            let mut rigid = RigidArm::new(&arm, config.world.gravity, config.sim.integrator)?;
            drive(&mut rigid)?;
        }
    }
    Ok(RunResult {
        controller,
        engine,
        cycles: metrics.into_cycles(),
    })
}

/// One row of Table I: the energy of the window ending at `time_s`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableRow {
    pub time_s: f64,
    pub pd_j: Option<f64>,
    pub tacit_j: Option<f64>,
    pub paper_pd_j: Option<f64>,
    pub paper_tacit_j: Option<f64>,
}

/// Table I from a PD run and a tacit run, at the configured times, beside the
/// paper's values where the paper has the time.
pub fn table1(config: &Config, pd: &RunResult, tacit: &RunResult) -> Vec<TableRow> {
    let dt = config.sim.control_period;
    config
        .metrics
        .table_times
        .iter()
        .map(|&t| {
            let paper = PAPER_TABLE1.iter().find(|r| (r.0 - t).abs() < 1e-9);
            TableRow {
                time_s: t,
                pd_j: window_ending_at(&pd.cycles, t, dt).map(|c| c.energy_j),
                tacit_j: window_ending_at(&tacit.cycles, t, dt).map(|c| c.energy_j),
                paper_pd_j: paper.map(|r| r.1),
                paper_tacit_j: paper.map(|r| r.2),
            }
        })
        .collect()
}

/// Writes Table I as CSV: `time_s,pd_j,tacit_j,paper_pd_j,paper_tacit_j`;
/// a missing value is an empty field.
pub fn write_table1(path: &Path, rows: &[TableRow]) -> anyhow::Result<()> {
    let mut f = AtomicFile::create(path)?;
    {
        let mut w = csv::Writer::from_writer(f.writer());
        w.write_record(["time_s", "pd_j", "tacit_j", "paper_pd_j", "paper_tacit_j"])?;
        let cell = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_default();
        for r in rows {
            w.write_record([
                format!("{}", r.time_s),
                cell(r.pd_j),
                cell(r.tacit_j),
                cell(r.paper_pd_j),
                cell(r.paper_tacit_j),
            ])?;
        }
        w.flush()?;
    }
    f.commit()
}

/// Formats Table I for the terminal.
pub fn format_table1(rows: &[TableRow]) -> String {
    let cell = |v: Option<f64>| {
        v.map(|x| format!("{x:>9.2}"))
            .unwrap_or(format!("{:>9}", "-"))
    };
    let mut s = format!(
        "{:>8} {:>9} {:>9} {:>9} {:>9}\n",
        "time (s)", "PD (J)", "tacit (J)", "paper PD", "paper tac"
    );
    for r in rows {
        s += &format!(
            "{:>8} {} {} {} {}\n",
            r.time_s,
            cell(r.pd_j),
            cell(r.tacit_j),
            cell(r.paper_pd_j),
            cell(r.paper_tacit_j)
        );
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
        s += &format!(
            "{:>6} {:>10.3} {:>10.4} {:>10.4} {:>10.5} {:>10.4} {:>10.4}\n",
            c.t_end,
            c.energy_j,
            c.work_abs_j,
            c.work_pos_j,
            c.rms_error_m,
            c.vertical_displacement_m,
            c.shoulder_torque_p2p_nm
        );
    }
    s
}
