//! The joint torques of a recorded run decomposed in the manner of Bastian
//! et al. (1996) and Gribble & Ostry (1999): with the arm's mass matrix M,
//! its velocity (Coriolis and centripetal) terms h and its gravity torques
//! G, at each sample and for each joint i,
//!
//! - NET_i = M_ii thetaddot_i, the torque that accelerates joint i alone;
//! - GRAV_i = -G_i, gravity's;
//! - INT_i = -sum over j != i of M_ij thetaddot_j - h_i, the interaction
//!   torque the other segments' motion exerts;
//! - MUS_i = tau_i, the controller's ("muscle") torque;
//!
//! so that NET = MUS + GRAV + INT, the equations of motion
//! M thetaddot + h + G = tau read joint by joint. The accelerations are the
//! engine's own: the difference of the rates over each sample step. The
//! residual of the identity is reported: round-off on the rigid engine
//! (whose step is exactly this), the integrator's difference on ODE.

use nalgebra::DMatrix;
use serde::Serialize;

use crate::config::Config;
use crate::sim::engine::{EngineError, PlanarChain};
use crate::sim::series::Series;
use crate::sim::ParameterError;

/// The four torques of every joint at every sample but the last (N m).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decomposition {
    /// The sample times (s).
    pub t: Vec<f64>,
    /// NET, per joint.
    pub net: Vec<Vec<f64>>,
    /// GRAV, per joint.
    pub grav: Vec<Vec<f64>>,
    /// INT, per joint.
    pub int: Vec<Vec<f64>>,
    /// MUS, per joint.
    pub mus: Vec<Vec<f64>>,
    /// The largest |NET - (MUS + GRAV + INT)| over every joint and sample.
    pub residual_max_nm: f64,
}

/// Why a series could not be decomposed.
#[derive(Debug, thiserror::Error)]
pub enum DecompositionError {
    /// The configuration's arm is not valid.
    #[error(transparent)]
    Arm(#[from] ParameterError),
    /// The arm's dynamics could not be built.
    #[error(transparent)]
    Dynamics(#[from] EngineError),
    /// The series is not of this arm.
    #[error("the series has {series} joints, the configuration's arm {arm}")]
    Joints {
        /// The series' joints.
        series: usize,
        /// The arm's.
        arm: usize,
    },
}

/// Decomposes the torques of `s`, a run of `config`'s arm.
///
/// # Errors
///
/// A [`DecompositionError`] when the arm is invalid or not the series'.
pub fn decompose(s: &Series, config: &Config) -> Result<Decomposition, DecompositionError> {
    let arm = config.arm()?;
    let n = arm.len();
    if s.joints() != n {
        return Err(DecompositionError::Joints {
            series: s.joints(),
            arm: n,
        });
    }
    let mut chain = PlanarChain::new(&arm, config.world.gravity)?;
    // With a load, the arm's dynamics from the moment it is taken.
    let mut loaded = if config.load.is_active() {
        let arm = config.arm_at(config.load.at)?;
        Some((
            config.load.at,
            PlanarChain::new(&arm, config.world.gravity)?,
        ))
    } else {
        None
    };
    let steps = s.len().saturating_sub(1);
    let col = || vec![Vec::with_capacity(steps); n];
    let (mut net, mut grav, mut int, mut mus) = (col(), col(), col(), col());
    let mut m = DMatrix::zeros(n, n);
    let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut g, mut bias) = (vec![0.0; n], vec![0.0; n]);
    let mut residual: f64 = 0.0;
    for k in 0..steps {
        let dt = s.t[k + 1] - s.t[k];
        for i in 0..n {
            q[i] = s.theta[i][k];
            qd[i] = s.omega[i][k];
            qdd[i] = (s.omega[i][k + 1] - s.omega[i][k]) / dt;
        }
        let chain = match &mut loaded {
            Some((at, c)) if s.t[k] >= *at - 1e-9 => c,
            _ => &mut chain,
        };
        chain.mass_matrix(&q, &mut m);
        chain.gravity_torque(&q, &mut g);
        chain.bias(&q, &qd, &mut bias);
        for i in 0..n {
            // The velocity terms: the bias without gravity.
            let h = bias[i] - g[i];
            let coupled: f64 = (0..n).filter(|&j| j != i).map(|j| m[(i, j)] * qdd[j]).sum();
            let (ne, gr, it, mu) = (m[(i, i)] * qdd[i], -g[i], -coupled - h, s.tau[i][k]);
            residual = residual.max((ne - (mu + gr + it)).abs());
            net[i].push(ne);
            grav[i].push(gr);
            int[i].push(it);
            mus[i].push(mu);
        }
    }
    Ok(Decomposition {
        t: s.t[..steps].to_vec(),
        net,
        grav,
        int,
        mus,
        residual_max_nm: residual,
    })
}
