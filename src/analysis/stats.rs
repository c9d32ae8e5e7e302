//! The few statistics the measures, the claims and the searches share, each
//! written once. Sums run in the order of the data, so that a result does not
//! depend on which caller computed it.

/// The arithmetic mean of `v` (NaN when empty).
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The root mean square of `v` (0 when empty).
pub fn rms(v: impl IntoIterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x * x;
        n += 1;
    }
    (s / n.max(1) as f64).sqrt()
}

/// The mean of the squares of residuals that may be missing: infinite when
/// one is missing or not finite, or when there are none (a fit with a
/// missing cell is no fit).
pub fn mean_square_of_residuals(r: &[Option<f64>]) -> f64 {
    if r.is_empty() || !r.iter().all(|x| x.is_some_and(f64::is_finite)) {
        return f64::INFINITY;
    }
    r.iter().map(|x| x.unwrap().powi(2)).sum::<f64>() / r.len() as f64
}

/// The root mean square of residuals that may be missing (infinite as
/// [`mean_square_of_residuals`]).
pub fn rms_of_residuals(r: &[Option<f64>]) -> f64 {
    mean_square_of_residuals(r).sqrt()
}

/// Pearson's correlation coefficient of `a` and `b` (equal lengths; NaN
/// when either is constant).
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    sab / (saa * sbb).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        let a = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(mean(&a), 2.5);
        approx::assert_relative_eq!(pearson(&a, &a), 1.0, epsilon = 1e-12);
        let b: Vec<f64> = a.iter().map(|v| -2.0 * v + 1.0).collect();
        approx::assert_relative_eq!(pearson(&a, &b), -1.0, epsilon = 1e-12);
        assert!(pearson(&a, &[1.0; 4]).is_nan());
        approx::assert_relative_eq!(rms([3.0, -3.0]), 3.0);
        assert_eq!(rms(std::iter::empty()), 0.0);
        assert_eq!(rms_of_residuals(&[Some(3.0), Some(-4.0)]), 12.5f64.sqrt());
        assert!(rms_of_residuals(&[Some(1.0), None]).is_infinite());
        assert!(rms_of_residuals(&[Some(f64::NAN)]).is_infinite());
        assert!(rms_of_residuals(&[]).is_infinite());
    }
}
