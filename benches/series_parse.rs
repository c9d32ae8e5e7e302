//! Reading the paper's 60-s run back from its time-series CSV (60,000 rows
//! of the 3-joint arm, about 15 MB, as `reach run` writes it): what
//! `reach plot` and `reach animate` spend before they draw. The parser is
//! written by hand: `Series::parse` (src/io/series.rs) says what the csv
//! crate measured against it.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use ode::World;
use tacit_reach::config::laws::Law;
use tacit_reach::config::Config;
use tacit_reach::io::SeriesWriter;
use tacit_reach::sim::driver;
use tacit_reach::sim::engine::OdeArm;
use tacit_reach::sim::kinematics::Kinematics;
use tacit_reach::sim::series::Series;

/// The CSV of the paper's tacit run on ODE.
fn paper_series_csv() -> Vec<u8> {
    let config = Config::paper();
    let arm = config.arm().unwrap();
    let kin = Kinematics::new(arm.lengths());
    let world = World::new().unwrap();
    let mut engine = OdeArm::new(&world, &arm, &config.ode_settings()).unwrap();
    let mut ctrl = config.controller(Law::TACIT);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tacit.csv");
    let mut writer = SeriesWriter::create(&path, arm.len()).unwrap();
    driver::run(
        &mut engine,
        &mut ctrl,
        &config.target,
        &kin,
        &config.timing(),
        &mut writer,
    )
    .unwrap();
    writer.finish().unwrap();
    std::fs::read(&path).unwrap()
}

fn series_parse(c: &mut Criterion) {
    let csv = paper_series_csv();
    assert_eq!(Series::parse(&csv[..], "tacit.csv").unwrap().len(), 60_000);
    let mut group = c.benchmark_group("series_parse_60s");
    group.sample_size(30);
    group.throughput(Throughput::Bytes(csv.len() as u64));
    group.bench_function("parse", |b| {
        b.iter(|| Series::parse(&csv[..], "tacit.csv").unwrap())
    });
    group.finish();
}

criterion_group!(benches, series_parse);
criterion_main!(benches);
