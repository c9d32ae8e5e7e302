//! The wrapper never lets ODE abort the process.
//!
//! Random programs of wrapper calls (bodies, masses, state setters, hinges,
//! anchors, axes, torques, world settings, both steppers) on one world, and
//! masses with arbitrary inertia tensors, are driven with arbitrary values,
//! valid and invalid (NaN, infinities, zeros, negatives, subnormals, huge and
//! tiny magnitudes, tensors at the edge of positive definiteness). Every call
//! must end in `Ok` or `Err`.
//!
//! ODE reports a fatal error by calling `abort()`, which no Rust code can catch.
//! The properties therefore run in a forked child process (proptest's `fork`):
//! an abort fails the case that was running, with its input, instead of killing
//! the whole test binary without a word. `NO_ABORT_TRACE=1` runs the cases
//! in-process printing each input, `NO_ABORT_SCALE=k` runs k times the cases
//! (`common/mod.rs`), and the ignored `replay` test reruns a printed program.
//!
//! The tests of the aborts these properties found (each was a SIGABRT in
//! ODE 0.16.2 before the wrapper checked for it) are no_abort_regressions.rs.
//! The root crate's `tests/no_abort.rs` drives the arm built on this wrapper and the
//! configuration the same way, with the same strategies (`common/mod.rs`).

mod common;

use common::{config, mostly_in, torque, trace, wild};
use ode::{Body, Hinge, Mass, OdeError, World};
use proptest::collection::vec;
use proptest::prelude::*;

fn wild3() -> impl Strategy<Value = [f64; 3]> {
    [wild(), wild(), wild()]
}

/// Mostly a modest vector, sometimes a wild one.
fn vec3() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        3 => [-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64],
        2 => wild3(),
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => mostly_in(1e-5, 0.1),
        2 => wild(),
        1 => Just(10.0),
    ]
}

// ---------------------------------------------------------------------------
// Programs: random sequences of wrapper calls on one world.

#[derive(Debug, Clone)]
enum Op {
    Body,
    Mass(usize, f64, [f64; 3], [f64; 3]),
    Position(usize, [f64; 3]),
    Quaternion(usize, [f64; 4]),
    LinearVelocity(usize, [f64; 3]),
    AngularVelocity(usize, [f64; 3]),
    /// A hinge from body `child` to body `parent`, or to the environment.
    Hinge(usize, Option<usize>),
    /// A hinge from one of this world's bodies to a body of another world.
    ForeignHinge(usize),
    Anchor(usize, [f64; 3]),
    Axis(usize, [f64; 3]),
    Torque(usize, f64),
    Gravity([f64; 3]),
    Erp(f64),
    Cfm(f64),
    Iterations(u16),
    Step(f64, u8),
    QuickStep(f64, u8),
}

fn quaternion() -> impl Strategy<Value = [f64; 4]> {
    prop_oneof![
        3 => [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
        2 => [wild(), wild(), wild(), wild()],
        1 => wild().prop_map(|x| [x, 0.0, 0.0, 0.0]),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    let i = 0usize..8;
    prop_oneof![
        4 => Just(Op::Body),
        3 => (i.clone(), mostly_in(1e-9, 1e9), [mostly_in(1e-12, 1e9), mostly_in(1e-12, 1e9), mostly_in(1e-12, 1e9)], prop_oneof![3 => Just([0.0; 3]), 1 => wild3()])
            .prop_map(|(b, m, d, o)| Op::Mass(b, m, d, o)),
        2 => (i.clone(), vec3()).prop_map(|(b, v)| Op::Position(b, v)),
        1 => (i.clone(), quaternion()).prop_map(|(b, q)| Op::Quaternion(b, q)),
        1 => (i.clone(), vec3()).prop_map(|(b, v)| Op::LinearVelocity(b, v)),
        1 => (i.clone(), vec3()).prop_map(|(b, v)| Op::AngularVelocity(b, v)),
        4 => (i.clone(), prop::option::weighted(0.6, i.clone())).prop_map(|(c, p)| Op::Hinge(c, p)),
        1 => i.clone().prop_map(Op::ForeignHinge),
        2 => (i.clone(), vec3()).prop_map(|(h, v)| Op::Anchor(h, v)),
        2 => (i.clone(), prop_oneof![2 => Just([0.0, 0.0, 1.0]), 2 => vec3()]).prop_map(|(h, v)| Op::Axis(h, v)),
        2 => (i.clone(), torque()).prop_map(|(h, t)| Op::Torque(h, t)),
        1 => prop_oneof![2 => Just([0.0, -9.81, 0.0]), 1 => wild3()].prop_map(Op::Gravity),
        1 => prop_oneof![2 => 0.0..=1.0f64, 1 => wild()].prop_map(Op::Erp),
        1 => prop_oneof![1 => Just(0.0), 1 => mostly_in(1e-12, 1e6), 1 => wild()].prop_map(Op::Cfm),
        1 => any::<u16>().prop_map(Op::Iterations),
        3 => (step_size(), 1u8..=50).prop_map(|(dt, k)| Op::Step(dt, k)),
        2 => (step_size(), 1u8..=50).prop_map(|(dt, k)| Op::QuickStep(dt, k)),
    ]
}

/// Reads every getter of every body and hinge: none may touch invalid state.
fn read_all(bodies: &[Body<'_>], hinges: &[Hinge<'_>]) {
    for b in bodies {
        std::hint::black_box((
            b.position(),
            b.quaternion(),
            b.rotation(),
            b.linear_velocity(),
            b.angular_velocity(),
            b.mass(),
        ));
    }
    for h in hinges {
        std::hint::black_box((h.angle(), h.angle_rate(), h.anchor(), h.axis()));
    }
}

fn run_program(ops: &[Op]) {
    let world = World::new().unwrap();
    let other = World::new().unwrap();
    let stranger = other.create_body();
    let mut bodies: Vec<Body<'_>> = Vec::new();
    let mut hinges: Vec<Hinge<'_>> = Vec::new();
    // Results are deliberately ignored: Ok and Err are both fine outcomes.
    for op in ops {
        let body = |i: usize| (!bodies.is_empty()).then(|| bodies[i % bodies.len()]);
        let hinge = |i: usize| (!hinges.is_empty()).then(|| hinges[i % hinges.len()]);
        match op {
            Op::Body => bodies.push(world.create_body()),
            Op::Mass(b, m, d, o) => {
                if let (Some(b), Ok(mass)) = (body(*b), Mass::new(*m, *d, *o)) {
                    b.set_mass(&mass);
                }
            }
            Op::Position(b, v) => {
                if let Some(x) = body(*b) {
                    let _ = x.set_position(*v);
                }
            }
            Op::Quaternion(b, q) => {
                if let Some(x) = body(*b) {
                    let _ = x.set_quaternion(*q);
                }
            }
            Op::LinearVelocity(b, v) => {
                if let Some(x) = body(*b) {
                    let _ = x.set_linear_velocity(*v);
                }
            }
            Op::AngularVelocity(b, v) => {
                if let Some(x) = body(*b) {
                    let _ = x.set_angular_velocity(*v);
                }
            }
            Op::Hinge(c, p) => {
                if let Some(child) = body(*c) {
                    let parent = p.and_then(body);
                    if let Ok(h) = world.create_hinge(child, parent) {
                        hinges.push(h);
                    }
                }
            }
            Op::ForeignHinge(c) => {
                if let Some(child) = body(*c) {
                    let a = world.create_hinge(child, Some(stranger));
                    let b = world.create_hinge(stranger, Some(child));
                    assert!(matches!(a, Err(OdeError::ForeignWorld { .. })));
                    assert!(matches!(b, Err(OdeError::ForeignWorld { .. })));
                }
            }
            Op::Anchor(h, v) => {
                if let Some(x) = hinge(*h) {
                    let _ = x.set_anchor(*v);
                }
            }
            Op::Axis(h, v) => {
                if let Some(x) = hinge(*h) {
                    let _ = x.set_axis(*v);
                }
            }
            Op::Torque(h, t) => {
                if let Some(x) = hinge(*h) {
                    let _ = x.add_torque(*t);
                }
            }
            Op::Gravity(g) => {
                let _ = world.set_gravity(*g);
            }
            Op::Erp(x) => {
                let _ = world.set_erp(*x);
            }
            Op::Cfm(x) => {
                let _ = world.set_cfm(*x);
            }
            Op::Iterations(k) => {
                let _ = world.set_quick_step_iterations(*k);
            }
            Op::Step(dt, k) => {
                for _ in 0..*k {
                    let _ = world.step(*dt);
                }
            }
            Op::QuickStep(dt, k) => {
                for _ in 0..*k {
                    let _ = world.quick_step(*dt);
                }
            }
        }
        read_all(&bodies, &hinges);
    }
    // Finally step whatever was built, as a simulation would.
    for _ in 0..20 {
        let _ = world.step(1e-3);
        let _ = world.quick_step(1e-3);
    }
    read_all(&bodies, &hinges);
}

// ---------------------------------------------------------------------------
// Mass properties.

/// Inertia tensors that are positive definite only just, or only just not,
/// and badly conditioned: `R diag(l) R^T` for a random rotation R and
/// principal moments `l` spread over the whole accepted range and beyond.
fn near_singular_inertia() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    (
        [
            mostly_in(1e-13, 1e10),
            mostly_in(1e-13, 1e10),
            mostly_in(1e-13, 1e10),
        ],
        [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64],
    )
        .prop_map(|(l, q)| {
            let n = q.iter().map(|c| c * c).sum::<f64>().sqrt().max(1e-3);
            let [w, x, y, z] = q.map(|c| c / n);
            let r = [
                [
                    1.0 - 2.0 * (y * y + z * z),
                    2.0 * (x * y - w * z),
                    2.0 * (x * z + w * y),
                ],
                [
                    2.0 * (x * y + w * z),
                    1.0 - 2.0 * (x * x + z * z),
                    2.0 * (y * z - w * x),
                ],
                [
                    2.0 * (x * z - w * y),
                    2.0 * (y * z + w * x),
                    1.0 - 2.0 * (x * x + y * y),
                ],
            ];
            let a = |i: usize, j: usize| (0..3).map(|k| r[i][k] * l[k] * r[j][k]).sum::<f64>();
            ([a(0, 0), a(1, 1), a(2, 2)], [a(0, 1), a(0, 2), a(1, 2)])
        })
}

/// `[[d, o], [o, d']]`-like tensors with the off-diagonal at the edge of
/// positive definiteness: o = sqrt(d d') (1 - e) for tiny e.
fn edge_inertia() -> impl Strategy<Value = ([f64; 3], [f64; 3])> {
    (
        [
            mostly_in(1e-12, 1e9),
            mostly_in(1e-12, 1e9),
            mostly_in(1e-12, 1e9),
        ],
        prop_oneof![Just(0.0), mostly_in(1e-17, 1e-3), -1e-3..1e-3f64],
        0usize..3,
    )
        .prop_map(|(d, e, which)| {
            let mut o = [0.0; 3];
            let (i, j) = [(0, 1), (0, 2), (1, 2)][which];
            o[which] = (d[i] * d[j]).sqrt() * (1.0 - e);
            (d, o)
        })
}

fn mass_case() -> impl Strategy<Value = (f64, [f64; 3], [f64; 3])> {
    (
        mostly_in(1e-9, 1e9),
        prop_oneof![
            2 => (wild3(), wild3()),
            2 => near_singular_inertia(),
            2 => edge_inertia(),
        ],
    )
        .prop_map(|(m, (d, o))| (m, d, o))
}

proptest! {
    #![proptest_config(config(256))]

    /// A random sequence of wrapper calls (bodies, masses, state setters,
    /// hinges, anchors, axes, torques, world settings, both steppers).
    #[test]
    fn wrapper_programs_never_abort(ops in vec(op(), 1..40)) {
        trace(&ops);
        run_program(&ops);
    }

    /// `Mass::new` with arbitrary tensors; an accepted mass is set on a body
    /// (where ODE checks it again, fatally) and the body is stepped.
    #[test]
    fn masses_never_abort((m, d, o) in mass_case()) {
        trace(&(m, d, o));
        let Ok(mass) = Mass::new(m, d, o) else { return Ok(()); };
        let inertia = mass.inertia();
        prop_assert_eq!(inertia[0][1], inertia[1][0]);
        let world = World::new().unwrap();
        world.set_gravity([0.0, -9.81, 0.0]).unwrap();
        let body = world.create_body();
        body.set_mass(&mass);
        body.set_position([0.0, -0.2, 0.0]).unwrap();
        let _ = body.set_angular_velocity([0.3, -0.2, 1.0]);
        let hinge = world.create_hinge(body, None).unwrap();
        hinge.set_anchor([0.0, 0.0, 0.0]).unwrap();
        hinge.set_axis([0.0, 0.0, 1.0]).unwrap();
        for _ in 0..10 {
            let _ = hinge.add_torque(1.0);
            let _ = world.step(1e-3);
            let _ = world.quick_step(1e-3);
        }
    }
}

/// Replays the wrapper program in the file `NO_ABORT_REPLAY` names, written as
/// `NO_ABORT_TRACE` prints it (`[Body, Hinge(0, None), Step(0.001, 3)]`), to
/// reproduce or minimise an abort: `NO_ABORT_REPLAY=$PWD/case.txt cargo test -p
/// ode --test no_abort replay -- --ignored --nocapture` (the test runs in
/// `ode/`, so a relative path is read from there).
#[test]
#[ignore = "a debugging aid: needs NO_ABORT_REPLAY"]
fn replay() {
    let path = std::env::var("NO_ABORT_REPLAY").expect("NO_ABORT_REPLAY=<file>");
    let text = std::fs::read_to_string(path).unwrap();
    let ops = parse_program(text.trim().trim_start_matches("case: "));
    eprintln!("replaying {} ops", ops.len());
    run_program(&ops);
}

/// Parses the `Debug` form of a `Vec<Op>`.
fn parse_program(text: &str) -> Vec<Op> {
    let inner = text
        .trim()
        .strip_prefix('[')
        .unwrap()
        .strip_suffix(']')
        .unwrap();
    // Split at the commas between top-level ops (depth 0).
    let (mut ops, mut depth, mut start) = (Vec::new(), 0, 0);
    let bytes = inner.as_bytes();
    for (i, &c) in bytes.iter().enumerate() {
        match c {
            b'(' | b'[' => depth += 1,
            b')' | b']' => depth -= 1,
            b',' if depth == 0 => {
                ops.push(parse_op(inner[start..i].trim()));
                start = i + 1;
            }
            _ => {}
        }
    }
    if !inner[start..].trim().is_empty() {
        ops.push(parse_op(inner[start..].trim()));
    }
    ops
}

fn parse_op(text: &str) -> Op {
    let (name, args) = text.split_once('(').unwrap_or((text, ")"));
    let args = args.strip_suffix(')').unwrap();
    // Flatten: numbers in order, `None` as NaN, `Some(i)` as i.
    let nums: Vec<f64> = args
        .replace("Some(", "")
        .replace([')', '[', ']'], " ")
        .split([',', ' '])
        .filter(|t| !t.is_empty())
        .map(|t| {
            if t == "None" {
                f64::NAN
            } else {
                t.parse().unwrap()
            }
        })
        .collect();
    let v3 = |i: usize| [nums[i], nums[i + 1], nums[i + 2]];
    let u = |i: usize| nums[i] as usize;
    match name {
        "Body" => Op::Body,
        "Mass" => Op::Mass(u(0), nums[1], v3(2), v3(5)),
        "Position" => Op::Position(u(0), v3(1)),
        "Quaternion" => Op::Quaternion(u(0), [nums[1], nums[2], nums[3], nums[4]]),
        "LinearVelocity" => Op::LinearVelocity(u(0), v3(1)),
        "AngularVelocity" => Op::AngularVelocity(u(0), v3(1)),
        "Hinge" => Op::Hinge(u(0), (!nums[1].is_nan()).then(|| u(1))),
        "ForeignHinge" => Op::ForeignHinge(u(0)),
        "Anchor" => Op::Anchor(u(0), v3(1)),
        "Axis" => Op::Axis(u(0), v3(1)),
        "Torque" => Op::Torque(u(0), nums[1]),
        "Gravity" => Op::Gravity(v3(0)),
        "Erp" => Op::Erp(nums[0]),
        "Cfm" => Op::Cfm(nums[0]),
        "Iterations" => Op::Iterations(nums[0] as u16),
        "Step" => Op::Step(nums[0], nums[1] as u8),
        "QuickStep" => Op::QuickStep(nums[0], nums[1] as u8),
        _ => panic!("unknown op {name:?}"),
    }
}
