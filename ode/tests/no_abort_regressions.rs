//! Regressions of the no-abort property tests (no_abort.rs): inputs on
//! which ODE 0.16.2 aborted the process (SIGABRT) before the wrapper
//! rejected them, each refused now, and the world still steps after.

use ode::{Body, Hinge, Mass, OdeError, World};

/// A pendulum: one body hinged to the environment about +z.
fn pendulum(world: &World) -> (Body<'_>, Hinge<'_>) {
    world.set_gravity([0.0, -9.81, 0.0]).unwrap();
    let body = world.create_body();
    body.set_mass(&Mass::diagonal(1.0, [0.01; 3]).unwrap());
    body.set_position([0.1, -0.2, 0.0]).unwrap();
    let hinge = world.create_hinge(body, None).unwrap();
    hinge.set_anchor([0.0, 0.0, 0.0]).unwrap();
    hinge.set_axis([0.0, 0.0, 1.0]).unwrap();
    (body, hinge)
}

/// Steps that must still work after the refusals of a regression test.
fn steps_fine(world: &World) {
    for _ in 0..10 {
        world.step(1e-3).unwrap();
        world.quick_step(1e-3).unwrap();
    }
}

#[test]
fn a_subnormal_step_is_refused() {
    // ODE's 1/dt was infinite: NaN velocities, abort in dNormalize4.
    let world = World::new().unwrap();
    pendulum(&world);
    for dt in [5e-324, 1e-310, 1e-300, 1e-10] {
        assert!(matches!(world.step(dt), Err(OdeError::OutOfRange { .. })));
        assert!(matches!(
            world.quick_step(dt),
            Err(OdeError::OutOfRange { .. })
        ));
    }
    world.step(ode::MIN_STEP).unwrap();
    steps_fine(&world);
}

#[test]
fn an_overflowing_quaternion_is_refused() {
    // |q|^2 overflowed, ODE stored q = 0, and the next step aborted.
    let world = World::new().unwrap();
    let (body, _) = pendulum(&world);
    let q = [1e200, 0.0, 0.0, 0.0];
    assert!(matches!(
        body.set_quaternion(q),
        Err(OdeError::OutOfRange { .. })
    ));
    body.set_quaternion([1e100, 0.0, 0.0, 0.0]).unwrap();
    assert_eq!(body.quaternion(), [1.0, 0.0, 0.0, 0.0]);
    steps_fine(&world);
}

#[test]
fn an_overflowing_hinge_axis_is_refused() {
    // |a|^2 overflowed, ODE stored a zero axis, and a later step aborted.
    let world = World::new().unwrap();
    let body = world.create_body();
    let hinge = world.create_hinge(body, None).unwrap();
    let axis = [0.0, 0.1087038224836992, 1e200];
    assert!(matches!(
        hinge.set_axis(axis),
        Err(OdeError::OutOfRange { .. })
    ));
    hinge.add_torque(-41.5).unwrap();
    for _ in 0..8 {
        world.quick_step(10.0).unwrap();
    }
    body.set_angular_velocity([1.35, -0.31, -1.54]).unwrap();
    steps_fine(&world);
}

#[test]
fn a_far_anchor_is_refused() {
    // Lever arms of 1e300 m overflowed the constraint matrix to NaN.
    let world = World::new().unwrap();
    let (_, hinge) = pendulum(&world);
    assert!(matches!(
        hinge.set_anchor([1e300, 0.0, 0.0]),
        Err(OdeError::OutOfRange { .. })
    ));
    steps_fine(&world);
}

#[test]
fn closed_loops_of_hinges_are_refused() {
    // Two hinges on one body (to the environment) made the constraint matrix
    // singular with CFM 0, and the step aborted.
    let world = World::new().unwrap();
    world.set_cfm(0.0).unwrap();
    let (body, _) = pendulum(&world);
    assert_eq!(
        world.create_hinge(body, None).unwrap_err(),
        OdeError::ClosedLoop
    );
    // A triangle: a - environment, b - environment, then a - b.
    let a = world.create_body();
    let b = world.create_body();
    world.create_hinge(a, None).unwrap();
    world.create_hinge(b, None).unwrap();
    assert_eq!(
        world.create_hinge(a, Some(b)).unwrap_err(),
        OdeError::ClosedLoop
    );
    // Two hinges between the same pair of free bodies.
    let c = world.create_body();
    let d = world.create_body();
    world.create_hinge(c, Some(d)).unwrap();
    assert_eq!(
        world.create_hinge(d, Some(c)).unwrap_err(),
        OdeError::ClosedLoop
    );
    // A chain is a tree: fine.
    let e = world.create_body();
    world.create_hinge(e, Some(c)).unwrap();
    steps_fine(&world);
}

#[test]
fn huge_cfm_and_gravity_are_refused() {
    // CFM / dt was infinite; the factorisation computed inf - inf.
    let world = World::new().unwrap();
    pendulum(&world);
    assert!(world.set_cfm(f64::MAX).is_err());
    assert!(world.set_cfm(ode::MAX_CFM * 2.0).is_err());
    assert!(world.set_gravity([0.0, -1e308, 0.0]).is_err());
    world.set_cfm(ode::MAX_CFM).unwrap();
    steps_fine(&world);
}

#[test]
fn inertia_tensors_ode_cannot_use_are_refused() {
    // Each was accepted once; dBodySetMass or the first step then aborted.
    let cases = [
        // ODE's own Cholesky rounded a pivot to <= 0 (dMassCheck).
        (
            1.0,
            [1.0, 1.2847826373797876e-12, 2652990.873863797],
            [0.0, 0.0, 0.0018462168377163168],
        ),
        // Pivots >= 1e-12 but a smallest principal moment of 1.6e-15.
        (
            1365.9541155877348,
            [5.476129051138774e-12, 2158.113026358593, 2685.317202793326],
            [0.0, 0.0001212487112516599, 0.0],
        ),
        // A condition number above 1e19.
        (
            1.7159351674697305e-6,
            [
                3.882800292353443e-6,
                46129699.681743056,
                3.34395368109358e-8,
            ],
            [13.383276358456428, 0.0, 0.0],
        ),
    ];
    for (m, d, o) in cases {
        let e = Mass::new(m, d, o).unwrap_err();
        assert!(
            matches!(e, OdeError::InertiaNotPositiveDefinite { .. }),
            "{e}"
        );
    }
}

#[test]
fn hinged_bodies_ode_cannot_solve_are_refused() {
    let ill = |r: Result<(), OdeError>| matches!(r, Err(OdeError::IllConditioned { .. }));
    // One body of 1e6 kg and 1e-9 kg m^2 hinged 50 m from its centre of mass
    // (m r^2 / I = 2.5e18): the step aborted.
    let world = World::new().unwrap();
    let body = world.create_body();
    body.set_mass(&Mass::diagonal(1e6, [1e-9; 3]).unwrap());
    body.set_position([0.0, -50.0, 0.0]).unwrap();
    let hinge = world.create_hinge(body, None).unwrap();
    hinge.set_anchor([0.0, 0.0, 0.0]).unwrap();
    hinge.set_axis([0.0, 0.0, 1.0]).unwrap();
    assert!(ill(world.step(1e-3)));
    assert!(ill(world.quick_step(1e-3)));
    // A better-matched mass makes it solvable.
    body.set_mass(&Mass::diagonal(1.0, [1.0; 3]).unwrap());
    steps_fine(&world);

    // Rotational: 1e-12 kg m^2 hinged to 4e4 kg m^2, no lever arms at all.
    let world = World::new().unwrap();
    let small = world.create_body();
    small.set_mass(&Mass::diagonal(1e-3, [1e-12; 3]).unwrap());
    let big = world.create_body();
    big.set_mass(&Mass::diagonal(1e5, [4e4; 3]).unwrap());
    world.create_hinge(small, None).unwrap();
    world.create_hinge(small, Some(big)).unwrap();
    assert!(ill(world.step(1e-3)));

    // Found by the wrapper programs: a light body of 1e-12 kg m^2 hinged at
    // its centre of mass, moved 1000 m, then hinged (anchor at the origin, so
    // 1000 m from it) to a body of ODE's default mass.
    let world = World::new().unwrap();
    let light = world.create_body();
    light.set_mass(&Mass::diagonal(1e-9, [7.5e-8, 1e-12, 2.8e-10]).unwrap());
    world.create_hinge(light, None).unwrap();
    let other = world.create_body();
    light.set_position([10.0, 0.0, 1000.0]).unwrap();
    world.create_hinge(light, Some(other)).unwrap();
    assert!(ill(world.step(1e-3)));
}

// ---------------------------------------------------------------------------
// Replaying a traced program.
