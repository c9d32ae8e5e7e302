//! The library ode-sys links against is the double-precision build it was generated for.

use std::ffi::{CStr, CString};

#[test]
fn dreal_is_f64() {
    assert_eq!(std::mem::size_of::<ode_sys::dReal>(), 8);
    // A compile-time identity: this only type-checks when dReal is f64.
    let x: ode_sys::dReal = 1.0_f64;
    assert_eq!(x, 1.0);
}

#[test]
fn library_is_double_precision() {
    // SAFETY: dInitODE2 is called once in this test binary's process; ODE's
    // configuration queries are valid after it.
    unsafe {
        assert_ne!(ode_sys::dInitODE2(0), 0, "dInitODE2 failed");
        let name = CString::new("ODE_double_precision").unwrap();
        assert_eq!(ode_sys::dCheckConfiguration(name.as_ptr()), 1);
        let single = CString::new("ODE_single_precision").unwrap();
        assert_eq!(ode_sys::dCheckConfiguration(single.as_ptr()), 0);
        let conf = CStr::from_ptr(ode_sys::dGetConfiguration()).to_string_lossy();
        assert!(conf.contains("ODE_double_precision"), "{conf}");
    }
}
