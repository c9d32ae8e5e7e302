//! Compiles the C side of the wrapper against the headers `ode-sys` found:
//! the trampolines that route ODE's error handlers into Rust
//! (`csrc/handlers.c`), and, with the `reference` feature, the hinge-chain
//! reference (`csrc/hinge_chain.c`) that checks the wrapper bit for bit and
//! serves as the benchmark baseline, and the plain-C floor of the rigid
//! engine's step (`csrc/rigid_floor.c`), a benchmark baseline only. ODE's
//! include path comes from ode-sys's
//! `links = "ode"` metadata (`DEP_ODE_INCLUDE`): pkg-config is probed once,
//! by ode-sys.

use std::env;

fn main() {
    for f in [
        "csrc/hinge_chain.c",
        "csrc/hinge_chain.h",
        "csrc/rigid_floor.c",
        "csrc/rigid_floor.h",
        "csrc/handlers.c",
        "build.rs",
    ] {
        println!("cargo:rerun-if-changed={f}");
    }
    let include = env::var_os("DEP_ODE_INCLUDE")
        .expect("ode-sys publishes DEP_ODE_INCLUDE (links = \"ode\" metadata)");
    let mut files = vec!["csrc/handlers.c"];
    if env::var_os("CARGO_FEATURE_REFERENCE").is_some() {
        files.push("csrc/hinge_chain.c");
        files.push("csrc/rigid_floor.c");
    }
    let mut build = cc::Build::new();
    build
        .files(&files)
        .define("dDOUBLE", None)
        // No fused multiply-add contraction, so that the C arithmetic is the
        // same IEEE operation sequence that the Rust side performs.
        .flag_if_supported("-ffp-contract=off")
        .opt_level(2)
        .warnings(true);
    for p in env::split_paths(&include) {
        build.include(p);
    }
    build.compile("ode_csrc");
}
