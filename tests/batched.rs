//! The batched rigid engine against the scalar one: every lane's time
//! series, per-cycle metrics, abandonment or error, and Table I, the bits of
//! the same configuration run alone, on configurations that include the
//! presets, per-joint gains, both integral modes, a load, lesions, other
//! targets, every physics step sampled (`sim.sampling = "physics"` with
//! sub-steps), runs that diverge or are abandoned while the others go on,
//! and runs that cannot share lanes. Short runs (4 s) keep it cheap.

use tacit_reach::config::laws::Law;
use tacit_reach::config::{Config, ValidConfig};
use tacit_reach::experiment::batched::{lane_job, run_lane_jobs, Keep, Kept, LaneJob, Outcome};
use tacit_reach::experiment::{self, run_all, RunOptions, RunResult};
use tacit_reach::sim::batched::{self, LaneObserver, LaneRun};
use tacit_reach::sim::control::Lesion;
use tacit_reach::sim::driver::Sample;
use tacit_reach::sim::driver::{DriverError, Observer};
use tacit_reach::sim::ends::SeriesEnds;
use tacit_reach::sim::engine::EngineKind;
use tacit_reach::sim::metrics::CycleLimits;
use tacit_reach::Series;

fn config(preset: &str, sets: &[&str]) -> ValidConfig {
    let mut all = vec!["sim.duration=4".to_string(), "sim.engine=\"rigid\"".into()];
    all.extend(sets.iter().map(|s| s.to_string()));
    Config::load_preset(preset, None, &all).unwrap()
}

/// The configurations drawn: (name, configuration with its controller).
fn drawn() -> Vec<(String, ValidConfig)> {
    let mut v = Vec::new();
    let mut add = |name: &str, c: ValidConfig| {
        for kind in Law::PAPER {
            v.push((
                format!("{name} {}", kind.name()),
                c.for_run(kind, EngineKind::Rigid),
            ));
        }
    };
    add("paper", config("paper", &[]));
    add("table1-level", config("table1-level", &[]));
    add("table1-fit", config("table1-fit", &[]));
    add(
        "per-joint gains",
        config(
            "paper",
            &[
                "controller.a=[0.3,0.6,0.2]",
                "controller.b=[1.2,0.8,0.4]",
                "controller.c=[0.5,1.5,2.0]",
                "controller.k=140",
            ],
        ),
    );
    add(
        "output",
        config("paper", &["controller.integral=\"output\""]),
    );
    add(
        "output diverging",
        config(
            "paper",
            &["controller.integral=\"output\"", "controller.c=[40,40,40]"],
        ),
    );
    add("load", config("paper", &["load.mass=0.5", "load.at=1.5"]));
    add(
        "hold",
        config("paper", &["lesion.kind=\"hold\"", "lesion.at=2"]),
    );
    add(
        "reset",
        config("table1-level", &["lesion.kind=\"reset\"", "lesion.at=1"]),
    );
    add("amplitude", config("paper", &["target.amplitude=0.15"]));
    add("frequency", config("paper", &["target.frequency=1"]));
    add("gravity", config("paper", &["world.gravity=[0.5,-9.81]"]));
    add("rk4", config("paper", &["sim.integrator=\"rk4\""]));
    add("substeps", config("paper", &["sim.substeps=2"]));
    // Every physics step sampled: the fidelity study's regimes of more
    // than one physics step a period.
    let physics = |n: &str| {
        [
            format!("sim.substeps={n}"),
            "sim.sampling=\"physics\"".into(),
        ]
    };
    let sets = |n: &str, more: &[&str]| {
        let mut v: Vec<String> = physics(n).to_vec();
        v.extend(more.iter().map(|s| s.to_string()));
        v
    };
    let with = |preset: &str, all: Vec<String>| {
        let all: Vec<&str> = all.iter().map(String::as_str).collect();
        config(preset, &all)
    };
    add("physics", with("paper", sets("3", &[])));
    add(
        "physics diverging",
        with(
            "paper",
            sets(
                "2",
                &["controller.integral=\"output\"", "controller.c=[40,40,40]"],
            ),
        ),
    );
    add(
        "physics reset",
        with(
            "table1-level",
            sets("2", &["lesion.kind=\"reset\"", "lesion.at=1"]),
        ),
    );
    add(
        "physics load",
        with("paper", sets("4", &["load.mass=0.5", "load.at=1.5"])),
    );
    // So stiff and undamped that a wrist rate passes its bound between two
    // control steps: the state's check inside the period ends it.
    add(
        "physics stiff",
        with(
            "paper",
            sets("10", &["controller.k=1e6", "controller.b=[0,0,0]"]),
        ),
    );
    v
}

fn describe(r: &Result<RunResult, experiment::RunError>) -> String {
    match r {
        Ok(r) => format!("{:?} {:?} {:?}", r.controller, r.cycles, r.abandoned),
        Err(e) => format!("error: {e}"),
    }
}

/// The limits of a search: the table1-level and table1-fit runs (about 30 J
/// a cycle) abandoned at their first cycle while the paper's (11 J) go on.
const LIMITS: CycleLimits = CycleLimits {
    max_energy_j: 20.0,
    max_angle_rad: 6.0,
};

#[test]
fn every_run_in_lanes_gives_the_bits_of_the_run_alone() {
    let drawn = drawn();
    let configs: Vec<ValidConfig> = drawn.iter().map(|(_, c)| c.clone()).collect();
    for limits in [None, Some(LIMITS)] {
        let together = run_all(&configs, limits);
        let mut abandoned = 0;
        let mut failed = 0;
        for ((name, c), t) in drawn.iter().zip(&together) {
            let alone = experiment::run(c, RunOptions::new().limits(limits));
            assert_eq!(describe(t), describe(&alone), "{name}, limits {limits:?}");
            abandoned += usize::from(matches!(t, Ok(r) if r.abandoned.is_some()));
            failed += usize::from(t.is_err());
        }
        // The draw holds runs stopped early, beside those that finish.
        if limits.is_some() {
            assert!(abandoned > 0, "no run abandoned");
        } else {
            assert!(failed > 0, "no run diverged");
        }
    }
    // Table I of each PD and tacit pair.
    let together = run_all(&configs, None);
    for (pair, runs) in drawn.chunks(2).zip(together.chunks(2)) {
        if let (Ok(pd), Ok(tacit)) = (&runs[0], &runs[1]) {
            let c = &pair[0].1;
            let alone =
                |kind| experiment::run(&c.for_run(kind, EngineKind::Rigid), RunOptions::new());
            let (p, t) = (alone(Law::PD).unwrap(), alone(Law::TACIT).unwrap());
            assert_eq!(
                format!("{:?}", experiment::table1(c, pd, tacit)),
                format!("{:?}", experiment::table1(c, &p, &t)),
                "{}",
                pair[0].0
            );
        }
    }
}

/// Any order and any grouping gives the same results.
#[test]
fn the_grouping_does_not_matter() {
    let drawn = drawn();
    let configs: Vec<ValidConfig> = drawn.iter().map(|(_, c)| c.clone()).collect();
    let all = run_all(&configs, Some(LIMITS));
    let mut reversed = configs.clone();
    reversed.reverse();
    let back: Vec<String> = run_all(&reversed, Some(LIMITS))
        .iter()
        .rev()
        .map(describe)
        .collect();
    assert_eq!(all.iter().map(describe).collect::<Vec<_>>(), back);
    for (c, r) in configs.iter().zip(&all).take(5) {
        assert_eq!(
            describe(&run_all(std::slice::from_ref(c), Some(LIMITS))[0]),
            describe(r)
        );
    }
}

/// Records each lane's samples as a series.
struct Recorded(Vec<Series>);

impl LaneObserver for Recorded {
    fn observe(&mut self, lane: usize, sample: &Sample<'_>) {
        self.0[lane].observe(sample).unwrap();
    }
}

#[test]
fn a_lanes_series_is_the_series_of_the_run_alone() {
    let drawn = drawn();
    // Four that can share lanes: a tacit run, an output-mode one, a load, a lesion.
    let picked: Vec<&ValidConfig> = ["paper tacit", "output tacit", "load tacit", "hold tacit"]
        .iter()
        .map(|n| &drawn.iter().find(|(name, _)| name == n).unwrap().1)
        .collect();
    let lanes: Vec<LaneRun> = picked
        .iter()
        .map(|c| {
            let schedule_load = c.load.is_active().then(|| {
                (
                    (c.load.at / c.sim.control_period).round() as usize,
                    c.arm().unwrap().with_tip_load(c.load.mass).unwrap(),
                )
            });
            let lesion = (c.lesion.kind != Lesion::None).then(|| {
                (
                    (c.lesion.at / c.sim.control_period).round() as usize,
                    c.lesion.kind,
                )
            });
            LaneRun {
                arm: c.arm().unwrap(),
                gravity: c.world.gravity,
                law: tacit_reach::sim::batched::Eq1Lane {
                    gains: c.gains(),
                    integral: Some(c.controller.integral),
                },
                target: c.target.clone(),
                load: schedule_load,
                lesion,
            }
        })
        .collect();
    let timing = picked[0].timing();
    let mut rec = Recorded(vec![Series::with_capacity(3, timing.samples()); 4]);
    let outcomes =
        batched::run_observed(&lanes, &timing, picked[0].window_steps(), None, &mut rec).unwrap();
    for ((c, series), outcome) in picked.iter().zip(&rec.0).zip(&outcomes) {
        let mut alone = Series::with_capacity(3, timing.samples());
        let r = experiment::run(c, RunOptions::new().observe(&mut alone)).unwrap();
        assert_eq!(format!("{series:?}"), format!("{alone:?}"));
        assert_eq!(series.len(), timing.samples());
        assert_eq!(
            format!("{:?}", outcome.as_ref().unwrap().0),
            format!("{:?}", r.cycles)
        );
    }
}

/// Runs handed to the lanes late, while other lanes are mid-run (a stream
/// that has a run to give only at every third request), each give the
/// series, cycles, abandonment or error of the run alone: a lane that
/// frees takes the next run at its own step 0, whatever the others' steps.
#[test]
fn runs_handed_in_late_give_the_bits_of_the_run_alone() {
    let drawn = drawn();
    let lane_jobs: Vec<(usize, LaneJob)> = drawn
        .iter()
        .enumerate()
        .filter_map(|(i, (_, c))| lane_job(i, c, Keep::Series).map(|j| (i, j)))
        .collect();
    let group = lane_jobs[0].1.group();
    let mut late_starts = 0;
    let (mut ends_compared, mut series_compared) = (0, 0);
    for (limits, keep) in [None, Some(LIMITS)]
        .into_iter()
        .flat_map(|l| [(l, Keep::Series), (l, Keep::Ends)])
    {
        let mut jobs = lane_jobs
            .iter()
            .filter(|(_, j)| j.group() == group)
            .map(|(i, _)| lane_job(*i, &drawn[*i].1, keep).unwrap());
        let mut outcomes: Vec<(usize, Outcome)> = Vec::new();
        let mut asked = 0;
        while let Some(first) = jobs.next() {
            let next = |_| {
                asked += 1;
                let job = if asked % 3 == 0 { jobs.next() } else { None };
                late_starts += usize::from(job.is_some());
                job
            };
            run_lane_jobs(first, limits, next, |i, o| outcomes.push((i, o)));
        }
        assert!(outcomes.len() > 8, "{} runs", outcomes.len());
        for (i, outcome) in outcomes {
            let (name, c) = &drawn[i];
            let mut series = Series::with_capacity(3, c.timing().samples());
            let alone = experiment::run(c, RunOptions::new().limits(limits).observe(&mut series));
            let streamed = match &outcome {
                Ok((r, _)) => describe(&Ok(r.clone())),
                Err(e) => format!("error: {e}"),
            };
            assert_eq!(streamed, describe(&alone), "{name}, limits {limits:?}");
            // What the run kept is what the run alone records, or its ends.
            match (&outcome, alone.is_ok()) {
                (Ok((_, Some(Kept::Series(s)))), true) => {
                    assert_eq!(format!("{s:?}"), format!("{series:?}"), "{name}");
                    series_compared += 1;
                }
                (Ok((_, Some(Kept::Ends(e)))), true) => {
                    let of_alone = SeriesEnds::of(&series, c.window_steps());
                    assert_eq!(format!("{e:?}"), format!("{of_alone:?}"), "{name}");
                    ends_compared += 1;
                }
                (Ok((_, kept)), true) => panic!("{name}: kept {kept:?} for {keep:?}"),
                _ => {}
            }
        }
    }
    assert!(late_starts > 4, "{late_starts} runs started late");
    assert!(
        series_compared > 8 && ends_compared > 8,
        "{series_compared} series and {ends_compared} ends compared"
    );
}

/// With every physics step sampled, the lanes' series, cycles, abandonment
/// and errors are the run's alone (the samples inside each period under the
/// held torque, the state checked at each, the metrics at the physics step).
#[test]
fn a_physics_sampled_lanes_series_is_the_series_of_the_run_alone() {
    let picked: Vec<(String, ValidConfig)> = drawn()
        .into_iter()
        .filter(|(n, _)| n.starts_with("physics"))
        .collect();
    assert_eq!(picked.len(), 10);
    let configs: Vec<ValidConfig> = picked.iter().map(|(_, c)| c.clone()).collect();
    for (name, c) in &picked {
        assert!(batched_shares(c), "{name} runs in a lane");
    }
    let (mut abandoned, mut failed) = (0, 0);
    // Whether a run diverged inside a period (a window never closes
    // there: the control period must divide the task period).
    let mut diverged_inside = false;
    let inside = |t: f64, c: &ValidConfig| {
        let k = (t / c.sim.control_period).round();
        (k * c.sim.control_period - t).abs() > 1e-9
    };
    for limits in [None, Some(LIMITS)] {
        let together = tacit_reach::experiment::batched::run_all_recorded(&configs, limits);
        for ((name, c), t) in picked.iter().zip(together) {
            let mut alone = Series::with_capacity(3, c.timing().samples());
            let r = experiment::run(c, RunOptions::new().limits(limits).observe(&mut alone));
            match (t, r) {
                (Ok((tr, ts)), Ok(r)) => {
                    assert_eq!(format!("{ts:?}"), format!("{alone:?}"), "{name}");
                    assert_eq!(describe(&Ok(tr)), describe(&Ok(r.clone())), "{name}");
                    abandoned += usize::from(r.abandoned.is_some());
                }
                (Err(a), Err(b)) => {
                    assert_eq!(a.to_string(), b.to_string(), "{name}");
                    failed += 1;
                    if let experiment::RunError::Simulation(DriverError::Diverged { t, .. }) = b {
                        diverged_inside |= inside(t, c);
                    }
                }
                (t, r) => panic!("{name}: {:?} against {:?}", t.map(|t| t.0), r),
            }
        }
    }
    assert!(
        abandoned > 0 && failed > 0,
        "{abandoned} abandoned, {failed} failed"
    );
    assert!(diverged_inside, "a run diverged inside a period");
}

fn batched_shares(c: &ValidConfig) -> bool {
    tacit_reach::experiment::batched::shares_lanes(c)
}
