//! Compiles the C side of the project: the hinge-chain reference used to check
//! the safe wrapper bit for bit (and, later, as the benchmark baseline), and the
//! trampolines that route ODE's error handlers into Rust.

fn main() {
    for f in [
        "csrc/hinge_chain.c",
        "csrc/hinge_chain.h",
        "csrc/handlers.c",
        "build.rs",
    ] {
        println!("cargo:rerun-if-changed={f}");
    }
    // ode-sys has already probed pkg-config (and explained a failure); here we
    // only need the include path for the C files.
    let ode = pkg_config::Config::new()
        .atleast_version("0.16")
        .cargo_metadata(false)
        .probe("ode")
        .expect("libode >= 0.16 not found through pkg-config: install libode-dev (make deps)");
    let mut build = cc::Build::new();
    build
        .files(["csrc/hinge_chain.c", "csrc/handlers.c"])
        .define("dDOUBLE", None)
        // No fused multiply-add contraction, so that the C arithmetic is the
        // same IEEE operation sequence that the Rust side performs.
        .flag_if_supported("-ffp-contract=off")
        .opt_level(2)
        .warnings(true);
    for p in &ode.include_paths {
        build.include(p);
    }
    build.compile("reach_csrc");
}
