//! The safe wrapper alone: the physics of a hinged body against analytic
//! results, ODE's sign conventions, and values refused before they reach ODE.

use std::f64::consts::PI;

use ode::{has_configuration, Hinge, Mass, OdeError, World};

const G: f64 = 9.81;

#[test]
fn ode_is_double_precision() {
    assert!(has_configuration("ODE_double_precision").unwrap());
    assert!(ode::configuration()
        .unwrap()
        .contains("ODE_double_precision"));
}

/// A pendulum: one body of mass m, inertia i about its centre of mass,
/// hanging a distance d below a hinge to the static environment at the origin.
fn pendulum(world: &World, m: f64, i: f64, d: f64) -> Hinge<'_> {
    world.set_gravity([0.0, -G, 0.0]).unwrap();
    let body = world.create_body();
    body.set_mass(&Mass::diagonal(m, [i; 3]).unwrap());
    body.set_position([0.0, -d, 0.0]).unwrap();
    let hinge = world.create_hinge(body, None).unwrap();
    hinge.set_anchor([0.0, 0.0, 0.0]).unwrap();
    hinge.set_axis([0.0, 0.0, 1.0]).unwrap();
    hinge
}

#[test]
fn pendulum_small_angle_period() {
    let (m, i, d) = (0.5, 0.004, 0.2);
    let world = World::new().unwrap();
    world.set_erp(0.2).unwrap();
    world.set_cfm(0.0).unwrap();
    let hinge = pendulum(&world, m, i, d);
    // Start at the bottom with a small angular velocity: amplitude w0 / Omega,
    // about 0.01 rad, where the finite-amplitude correction is ~1e-5.
    let omega = (m * G * d / (i + m * d * d)).sqrt();
    let w0 = 0.01 * omega;
    let expected = 2.0 * PI * ((i + m * d * d) / (m * G * d)).sqrt();
    let dt = 1e-4;
    // Kick with a short torque impulse instead of setting velocities, which
    // keeps this test on the hinge API alone: tau * dt = I_pivot * w0.
    hinge.add_torque((i + m * d * d) * w0 / dt).unwrap();
    world.step(dt).unwrap();
    assert!(hinge.angle_rate() > 0.0);
    let mut last = hinge.angle();
    let mut t = dt;
    let mut crossings = Vec::new();
    while crossings.len() < 7 && t < 20.0 {
        world.step(dt).unwrap();
        t += dt;
        let a = hinge.angle();
        if last < 0.0 && a >= 0.0 {
            // Upward zero crossing, linearly interpolated.
            crossings.push(t - dt * a / (a - last));
        }
        last = a;
    }
    assert!(crossings.len() >= 2);
    let periods = (crossings.len() - 1) as f64;
    let measured = (crossings[crossings.len() - 1] - crossings[0]) / periods;
    let rel = (measured - expected).abs() / expected;
    assert!(
        rel < 0.005,
        "period {measured} s vs analytic {expected} s (relative error {rel:e})"
    );
}

/// docs/model.md section 3: the hinge angle is zero at attachment, and a +z torque
/// on a joint attached as (child, parent) makes the child's angle grow.
#[test]
fn sign_conventions() {
    let world = World::new().unwrap();
    world.set_gravity([0.0, 0.0, 0.0]).unwrap();
    let parent = world.create_body();
    parent.set_mass(&Mass::diagonal(1.0, [0.1; 3]).unwrap());
    parent.set_position([0.0, -0.5, 0.0]).unwrap();
    let child = world.create_body();
    child.set_mass(&Mass::diagonal(1.0, [0.1; 3]).unwrap());
    child.set_position([0.5, -1.0, 0.0]).unwrap();
    let shoulder = world.create_hinge(parent, None).unwrap();
    shoulder.set_anchor([0.0, 0.0, 0.0]).unwrap();
    shoulder.set_axis([0.0, 0.0, 1.0]).unwrap();
    let elbow = world.create_hinge(child, Some(parent)).unwrap();
    elbow.set_anchor([0.0, -1.0, 0.0]).unwrap();
    elbow.set_axis([0.0, 0.0, 1.0]).unwrap();
    assert_eq!(shoulder.angle(), 0.0);
    assert_eq!(elbow.angle(), 0.0);
    for _ in 0..100 {
        elbow.add_torque(0.5).unwrap();
        world.step(1e-3).unwrap();
    }
    assert!(elbow.angle() > 0.0, "elbow angle {}", elbow.angle());
    assert!(elbow.angle_rate() > 0.0);
    // The reaction -t acts on the parent: the upper segment turns clockwise.
    assert!(
        shoulder.angle() < 0.0,
        "shoulder angle {}",
        shoulder.angle()
    );
    // The rate is the axis component of the relative angular velocity.
    let rel = child.angular_velocity()[2] - parent.angular_velocity()[2];
    approx::assert_relative_eq!(elbow.angle_rate(), rel, max_relative = 1e-12);
}

#[test]
fn invalid_values_are_rejected_before_ode() {
    let world = World::new().unwrap();
    assert!(matches!(world.step(0.0), Err(OdeError::OutOfRange { .. })));
    assert!(matches!(
        world.step(-1e-3),
        Err(OdeError::OutOfRange { .. })
    ));
    assert!(matches!(
        world.step(f64::NAN),
        Err(OdeError::NotFinite { .. })
    ));
    assert!(matches!(
        world.quick_step(0.0),
        Err(OdeError::OutOfRange { .. })
    ));
    assert!(world.set_erp(1.5).is_err());
    assert!(world.set_cfm(-1.0).is_err());
    assert!(world.set_gravity([0.0, f64::INFINITY, 0.0]).is_err());
    let b = world.create_body();
    assert!(b.set_position([f64::NAN, 0.0, 0.0]).is_err());
    assert!(b.set_quaternion([0.0; 4]).is_err());
    assert!(b.set_rotation([[0.0; 3]; 3]).is_err());
    assert!(b
        .set_rotation([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
        .is_err());
    // A quarter turn about z is accepted and reads back.
    let quarter = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    b.set_rotation(quarter).unwrap();
    for (got, want) in b.rotation().iter().flatten().zip(quarter.iter().flatten()) {
        approx::assert_abs_diff_eq!(got, want, epsilon = 1e-12);
    }
    let q = b.quaternion();
    approx::assert_abs_diff_eq!(q[0], std::f64::consts::FRAC_1_SQRT_2, epsilon = 1e-12);
    b.set_quaternion([1.0, 0.0, 0.0, 0.0]).unwrap();
    assert!(matches!(
        world.create_hinge(b, Some(b)),
        Err(OdeError::SelfAttachment)
    ));
    let other = World::new().unwrap();
    let foreign = other.create_body();
    assert!(matches!(
        world.create_hinge(foreign, None),
        Err(OdeError::ForeignWorld { .. })
    ));
    assert!(matches!(
        world.create_hinge(b, Some(foreign)),
        Err(OdeError::ForeignWorld { .. })
    ));
    let h = world.create_hinge(b, None).unwrap();
    assert!(h.set_axis([0.0, 0.0, 0.0]).is_err());
    assert!(h.add_torque(f64::NAN).is_err());
    // The world is still usable after every rejection.
    world.step(1e-3).unwrap();
}

#[test]
fn a_world_moves_between_threads() {
    let world = World::new().unwrap();
    world.set_gravity([0.0, -G, 0.0]).unwrap();
    let b = world.create_body();
    b.set_mass(&Mass::diagonal(1.0, [0.1; 3]).unwrap());
    let world = std::thread::spawn(move || {
        world.step(0.01).unwrap();
        world
    })
    .join()
    .unwrap();
    world.step(0.01).unwrap();
}

/// Pushing a body ever faster ends in an error before ODE's quaternion update
/// could overflow and abort the process.
#[test]
fn runaway_state_is_an_error_not_an_abort() {
    let world = World::new().unwrap();
    let body = world.create_body();
    body.set_mass(&Mass::diagonal(1e-9, [1e-12; 3]).unwrap());
    let hinge = world.create_hinge(body, None).unwrap();
    hinge.set_axis([0.0, 0.0, 1.0]).unwrap();
    let mut result = Ok(());
    for _ in 0..10_000 {
        hinge.add_torque(1e9).unwrap();
        result = world.step(1.0);
        if result.is_err() {
            break;
        }
    }
    assert!(
        matches!(result, Err(OdeError::StateOutOfRange { .. })),
        "{result:?}"
    );
    assert!(body.set_angular_velocity([0.0, 0.0, 1e7]).is_err());
    assert!(world.step(11.0).is_err());
}
