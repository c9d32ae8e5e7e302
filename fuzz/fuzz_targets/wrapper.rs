//! The safe ODE wrapper directly: an arbitrary program of wrapper calls
//! (bodies, masses, state setters, hinges, anchors, axes, torques, world
//! settings, both steppers) on one world.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use ode::{Body, Hinge, Mass, World};

/// A number: any double, or one of modest size (`InRange(k)`: a sign and a
/// magnitude 10^-4 ..= 10^4 from k), so that programs reach ODE.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum Num {
    InRange(i16),
    Raw(f64),
}

impl Num {
    fn get(self) -> f64 {
        match self {
            Num::InRange(k) => {
                let m = 10f64
                    .powf(f64::from(k.unsigned_abs()) / f64::from(i16::MAX as u16) * 8.0 - 4.0);
                if k < 0 {
                    -m
                } else {
                    m
                }
            }
            Num::Raw(x) => x,
        }
    }
}

fn v3(v: [Num; 3]) -> [f64; 3] {
    v.map(Num::get)
}

#[derive(Debug, Arbitrary)]
enum Op {
    Body,
    Mass(u8, Num, [Num; 3], [Num; 3]),
    Position(u8, [Num; 3]),
    Quaternion(u8, [Num; 4]),
    LinearVelocity(u8, [Num; 3]),
    AngularVelocity(u8, [Num; 3]),
    Hinge(u8, Option<u8>),
    Anchor(u8, [Num; 3]),
    Axis(u8, [Num; 3]),
    Torque(u8, Num),
    Gravity([Num; 3]),
    Erp(Num),
    Cfm(Num),
    Iterations(u16),
    Step(Num, u8),
    QuickStep(Num, u8),
}

fuzz_target!(|ops: Vec<Op>| {
    let world = World::new().unwrap();
    let mut bodies: Vec<Body<'_>> = Vec::new();
    let mut hinges: Vec<Hinge<'_>> = Vec::new();
    for op in ops.iter().take(64) {
        let body = |i: u8| (!bodies.is_empty()).then(|| bodies[usize::from(i) % bodies.len()]);
        let hinge = |i: u8| (!hinges.is_empty()).then(|| hinges[usize::from(i) % hinges.len()]);
        match *op {
            Op::Body => {
                if bodies.len() < 16 {
                    bodies.push(world.create_body());
                }
            }
            Op::Mass(b, m, d, o) => {
                if let (Some(b), Ok(mass)) = (body(b), Mass::new(m.get(), v3(d), v3(o))) {
                    b.set_mass(&mass);
                }
            }
            Op::Position(b, v) => {
                if let Some(b) = body(b) {
                    let _ = b.set_position(v3(v));
                }
            }
            Op::Quaternion(b, q) => {
                if let Some(b) = body(b) {
                    let _ = b.set_quaternion(q.map(Num::get));
                }
            }
            Op::LinearVelocity(b, v) => {
                if let Some(b) = body(b) {
                    let _ = b.set_linear_velocity(v3(v));
                }
            }
            Op::AngularVelocity(b, v) => {
                if let Some(b) = body(b) {
                    let _ = b.set_angular_velocity(v3(v));
                }
            }
            Op::Hinge(c, p) => {
                if let Some(child) = body(c) {
                    if let Ok(h) = world.create_hinge(child, p.and_then(body)) {
                        hinges.push(h);
                    }
                }
            }
            Op::Anchor(h, v) => {
                if let Some(h) = hinge(h) {
                    let _ = h.set_anchor(v3(v));
                }
            }
            Op::Axis(h, v) => {
                if let Some(h) = hinge(h) {
                    let _ = h.set_axis(v3(v));
                }
            }
            Op::Torque(h, t) => {
                if let Some(h) = hinge(h) {
                    let _ = h.add_torque(t.get());
                }
            }
            Op::Gravity(g) => {
                let _ = world.set_gravity(v3(g));
            }
            Op::Erp(x) => {
                let _ = world.set_erp(x.get());
            }
            Op::Cfm(x) => {
                let _ = world.set_cfm(x.get());
            }
            Op::Iterations(k) => {
                let _ = world.set_quick_step_iterations(k);
            }
            Op::Step(dt, k) => {
                for _ in 0..k.min(32) {
                    let _ = world.step(dt.get());
                }
            }
            Op::QuickStep(dt, k) => {
                for _ in 0..k.min(32) {
                    let _ = world.quick_step(dt.get());
                }
            }
        }
    }
    for _ in 0..8 {
        let _ = world.step(1e-3);
        let _ = world.quick_step(1e-3);
    }
    for b in &bodies {
        std::hint::black_box((b.position(), b.quaternion(), b.angular_velocity()));
    }
    for h in &hinges {
        std::hint::black_box((h.angle(), h.angle_rate()));
    }
});
