//! Finds Debian's libode through pkg-config and generates the bindings with bindgen.
//!
//! This is the only build script of the workspace that probes pkg-config. What
//! it found is published to the build scripts of the crates that depend on
//! `ode-sys` directly, as `links = "ode"` metadata:
//!
//! - `DEP_ODE_INCLUDE`: libode's include folders, joined as a search path
//!   (`std::env::split_paths` reads it), for crates that compile C against
//!   ODE's headers;
//! - `DEP_ODE_VERSION`: the version pkg-config reported (such as `0.16.2`).

use std::env;
use std::path::PathBuf;

/// Oldest libode whose API and behaviour this project was written against.
const MIN_VERSION: &str = "0.16";

fn main() {
    println!("cargo:rerun-if-changed=wrapper.h");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=PKG_CONFIG_PATH");

    let lib = match pkg_config::Config::new()
        .atleast_version(MIN_VERSION)
        .probe("ode")
    {
        Ok(lib) => lib,
        Err(err) => {
            eprintln!(
                "\nerror: libode >= {MIN_VERSION} was not found through pkg-config ({err}).\n\
                 On Debian or Ubuntu install it with:\n\n    sudo apt-get install libode-dev pkg-config\n\n\
                 (or run `make deps` at the top of this repository)\n"
            );
            std::process::exit(1);
        }
    };

    // The bindings and the safe wrapper assume dReal == double. A single-precision
    // build would silently change every number, so refuse it here.
    let precision = pkg_config::get_variable("ode", "precision").unwrap_or_default();
    if precision != "dDOUBLE" {
        eprintln!(
            "\nerror: libode is built with precision `{precision}`; ode-sys needs the double-precision \
             build (pkg-config variable precision=dDOUBLE), which is what Debian's libode-dev ships.\n"
        );
        std::process::exit(1);
    }
    println!("cargo:rustc-cfg=ode_double_precision");
    // Metadata for the dependents' build scripts (see the module docs).
    let include = env::join_paths(&lib.include_paths)
        .expect("pkg-config's include paths contain no path separator");
    println!("cargo:include={}", include.to_string_lossy());
    println!("cargo:version={}", lib.version);
    println!("cargo:rustc-env=ODE_SYS_LIBODE_VERSION={}", lib.version);
    println!("cargo:rustc-check-cfg=cfg(ode_double_precision)");

    let mut builder = bindgen::Builder::default()
        .header("wrapper.h")
        .clang_arg("-DdDOUBLE")
        .allowlist_function("d.*")
        .allowlist_type("d.*")
        .allowlist_var("d.*")
        .layout_tests(true)
        .derive_default(true)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()));
    for path in &lib.include_paths {
        builder = builder.clang_arg(format!("-I{}", path.display()));
    }
    let bindings = builder
        .generate()
        .expect("bindgen failed to generate ODE bindings from wrapper.h");

    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindings
        .write_to_file(out.join("bindings.rs"))
        .expect("could not write bindings.rs");
}
