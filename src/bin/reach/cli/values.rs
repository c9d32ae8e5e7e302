//! The typed values of the command line: the controllers (found in the
//! registry of control laws, so that `--help` lists every registered law),
//! the engines, integrators, colour maps and energy readings.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::ValueEnum;

use tacit_reach::config::laws::{Law, Lineup};
use tacit_reach::report::figures::Colormap;
use tacit_reach::sim::engine::{EngineKind, Integrator};

/// Every registered law as a possible value, with its summary.
fn law_values() -> Vec<PossibleValue> {
    Law::all()
        .iter()
        .map(|l| PossibleValue::new(l.name()).help(l.summary()))
        .collect()
}

/// `--controller` of `reach run`: a registered law, by name.
pub fn law_parser() -> impl TypedValueParser<Value = Law> {
    PossibleValuesParser::new(law_values()).map(|s| Law::named(&s).expect("a registered name"))
}

/// The laws `reach xval` compares, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Laws(pub Vec<Law>);

/// `--controller` of `reach xval`: a registered law, or `both` (PD, then
/// tacit learning).
pub fn laws_parser() -> impl TypedValueParser<Value = Laws> {
    let mut values = law_values();
    values.push(PossibleValue::new("both").help("PD, then tacit learning"));
    PossibleValuesParser::new(values).map(|s| match Law::named(&s) {
        Some(l) => Laws(vec![l]),
        None => Laws(Law::PAPER.to_vec()),
    })
}

/// `--controllers` of `reach replicate`: a lineup of registered laws,
/// comma-separated, the baseline first.
pub fn lineup_parser(s: &str) -> Result<Lineup, String> {
    Lineup::parse(s).map_err(|e| {
        let e = e.to_string();
        e.strip_prefix("--controllers: ").unwrap_or(&e).to_string()
    })
}

/// The registered laws for a help text: `pd (PD control: ...), tacit
/// (...)`.
pub fn laws_help() -> String {
    Law::all()
        .iter()
        .map(|l| format!("{} ({})", l.name(), l.summary()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `--reading` of `reach assess`.
#[derive(Clone, Copy, ValueEnum)]
pub enum ReadingArg {
    /// E = 2 pi times the integral of |tau thetadot| over the window.
    #[value(name = "2pi-integral")]
    TwoPiIntegral,
    /// 2 pi times the mean power over the window (pi times the integral).
    #[value(name = "2pi-mean-power")]
    TwoPiMeanPower,
}

impl From<ReadingArg> for tacit_reach::study::evaluation::EnergyReading {
    fn from(r: ReadingArg) -> Self {
        match r {
            ReadingArg::TwoPiIntegral => Self::TwoPiIntegral,
            ReadingArg::TwoPiMeanPower => Self::TwoPiMeanPower,
        }
    }
}

/// `--engine` of `reach run` and `reach calibrate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EngineArg {
    /// The Open Dynamics Engine, as MatODE used it.
    Ode,
    /// The pure-Rust reduced-coordinate rigid-body engine, with the
    /// integrator of `sim.integrator`.
    Rigid,
}

impl From<EngineArg> for EngineKind {
    fn from(e: EngineArg) -> EngineKind {
        match e {
            EngineArg::Ode => EngineKind::Ode,
            EngineArg::Rigid => EngineKind::Rigid,
        }
    }
}

/// `--engine` of `reach replicate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EngineChoice {
    /// ODE only.
    Ode,
    /// The rigid engine only.
    Rigid,
    /// ODE, then the rigid engine.
    Both,
}

impl EngineChoice {
    /// The engines chosen, in order.
    pub fn kinds(self) -> &'static [EngineKind] {
        match self {
            EngineChoice::Ode => &[EngineKind::Ode],
            EngineChoice::Rigid => &[EngineKind::Rigid],
            EngineChoice::Both => &EngineKind::ALL,
        }
    }
}

/// `--integrator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IntegratorArg {
    /// Semi-implicit (symplectic) Euler: qd += h qdd(q, qd), then q += h qd
    /// with the new rate. First order; the integrator that matches ODE's
    /// `dWorldStep`.
    Sie,
    /// Classic fourth-order Runge-Kutta on (q, qd), the torque held constant
    /// over the step.
    Rk4,
}

impl From<IntegratorArg> for Integrator {
    fn from(i: IntegratorArg) -> Integrator {
        match i {
            IntegratorArg::Sie => Integrator::Sie,
            IntegratorArg::Rk4 => Integrator::Rk4,
        }
    }
}

/// `--colormap`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColormapArg {
    /// Matlab's "cool": cyan to magenta (the paper's PD).
    Cool,
    /// Matlab's "jet": dark blue, cyan, yellow, red (the paper's tacit).
    Jet,
}

impl From<ColormapArg> for Colormap {
    fn from(c: ColormapArg) -> Colormap {
        match c {
            ColormapArg::Cool => Colormap::Cool,
            ColormapArg::Jet => Colormap::Jet,
        }
    }
}
