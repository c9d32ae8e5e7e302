//! The local search of the calibration: Nelder-Mead on a bounded budget of
//! objective evaluations.

/// Nelder-Mead minimisation of `f` from `x0` with initial steps `step`, for
/// at most `evals` evaluations of `f`. Returns the best point and value.
pub(crate) fn nelder_mead(
    f: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    f0: f64,
    step: f64,
    evals: usize,
) -> (Vec<f64>, f64, usize) {
    let n = x0.len();
    let mut used = 0;
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(x0.to_vec(), f0)];
    for i in 0..n {
        if used >= evals {
            break;
        }
        let mut x = x0.to_vec();
        x[i] += step;
        let fx = f(&x);
        used += 1;
        simplex.push((x, fx));
    }
    let sort = |s: &mut Vec<(Vec<f64>, f64)>| s.sort_by(|a, b| a.1.total_cmp(&b.1));
    sort(&mut simplex);
    if simplex.len() < n + 1 {
        let (x, fx) = simplex.swap_remove(0);
        return (x, fx, used);
    }
    while used < evals {
        let worst = simplex[n].clone();
        let centroid: Vec<f64> = (0..n)
            .map(|j| simplex[..n].iter().map(|p| p.0[j]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            centroid
                .iter()
                .zip(&worst.0)
                .map(|(c, w)| c + t * (c - w))
                .collect()
        };
        let xr = along(1.0);
        let fr = f(&xr);
        used += 1;
        if fr < simplex[0].1 {
            if used < evals {
                let xe = along(2.0);
                let fe = f(&xe);
                used += 1;
                simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
            } else {
                simplex[n] = (xr, fr);
            }
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            if used >= evals {
                break;
            }
            let (xc, fc) = if fr < worst.1 {
                let x = along(0.5);
                let fx = f(&x);
                (x, fx)
            } else {
                let x = along(-0.5);
                let fx = f(&x);
                (x, fx)
            };
            used += 1;
            if fc < worst.1.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                // Shrink toward the best point.
                let best = simplex[0].0.clone();
                for p in simplex.iter_mut().skip(1) {
                    if used >= evals {
                        break;
                    }
                    p.0 = best
                        .iter()
                        .zip(&p.0)
                        .map(|(b, x)| b + 0.5 * (x - b))
                        .collect();
                    p.1 = f(&p.0);
                    used += 1;
                }
            }
        }
        sort(&mut simplex);
    }
    let (x, fx) = simplex.swap_remove(0);
    (x, fx, used)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_a_quadratic_minimum() {
        let mut f = |x: &[f64]| (x[0] - 1.0).powi(2) + 2.0 * (x[1] + 0.5).powi(2);
        let f0 = f(&[0.0, 0.0]);
        let (x, fx, used) = nelder_mead(&mut f, &[0.0, 0.0], f0, 0.5, 200);
        assert!(used <= 200);
        assert!(fx < 1e-6, "{fx} at {x:?}");
    }
}
