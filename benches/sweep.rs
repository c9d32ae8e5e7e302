//! A sweep of 200 runs (100 values of k, PD and tacit, 10 s each on ODE) with
//! one worker and with two: the parallel speed-up on this machine.

use criterion::{criterion_group, criterion_main, Criterion};

use tacit_reach::batch::sweep::{self, Options, Plan, Progress, Shard};

const SPEC: &str = r#"
description = "benchmark: 100 values of k x PD and tacit, 10 s each"
controllers = "both"

[base]
preset = "paper"
set = ["sim.duration=10"]

[[axis]]
key = "controller.k"
start = 50.0
stop = 150.0
count = 100
"#;

fn sweep_200(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("bench.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let plan = Plan::from_file(&spec).unwrap();
    assert_eq!(plan.runs.len(), 200);

    let mut group = c.benchmark_group("sweep_200");
    group.sample_size(10);
    for jobs in [1usize, 2] {
        group.bench_function(format!("jobs{jobs}"), |b| {
            b.iter(|| {
                let out = tempfile::tempdir().unwrap();
                let report = sweep::run(
                    &plan,
                    &Options {
                        out: out.path().to_path_buf(),
                        jobs,
                        shard: Shard::ALL,
                        resume: false,
                        any_version: false,
                        series: false,
                        progress: Progress::Quiet,
                        stop_after: None,
                    },
                )
                .unwrap();
                assert_eq!(report.failed, 0);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sweep_200);
criterion_main!(benches);
