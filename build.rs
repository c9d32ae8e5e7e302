//! Records the identity of the build for `reach --version`: the libode that
//! `ode-sys` found (its `links = "ode"` metadata, `DEP_ODE_VERSION`; the only
//! pkg-config probe of the workspace is ode-sys's own) and the build profile.
//! The C code of the project is compiled by the `ode` crate's build script.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let libode = std::env::var("DEP_ODE_VERSION")
        .expect("ode-sys publishes DEP_ODE_VERSION (links = \"ode\" metadata)");
    let profile = std::env::var("PROFILE").unwrap_or_else(|_| "unknown".into());
    println!("cargo:rustc-env=REACH_LIBODE_VERSION={libode}");
    println!("cargo:rustc-env=REACH_BUILD_PROFILE={profile}");
}
