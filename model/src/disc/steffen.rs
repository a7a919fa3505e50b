//! Monotone cubic Hermite interpolation on a uniform grid (Steffen 1990, A&A 239, 443):
//! node derivatives limited so the interpolant has no extremum between nodes, so a
//! step in the data (an opacity-regime jump of the thermal table) gives no overshoot.

/// Steffen's node derivatives of `y` on nodes spaced `h` apart (dy/dx).
pub fn derivatives(y: &[f64], h: f64) -> Vec<f64> {
    let n = y.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let s: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h).collect();
    let mut d = vec![0.0; n];
    for k in 1..n - 1 {
        let (a, b) = (s[k - 1], s[k]);
        if a * b > 0.0 {
            let p = 0.5 * (a + b);
            d[k] = a.signum() * a.abs().min(b.abs()).min(0.5 * p.abs()) * 2.0;
        }
    }
    // End points: the one-sided parabola, limited to keep monotonicity (Steffen eq. 26).
    let end = |s0: f64, s1: f64| {
        let p = 1.5 * s0 - 0.5 * s1;
        if p * s0 <= 0.0 {
            0.0
        } else if p.abs() > 2.0 * s0.abs() {
            2.0 * s0
        } else {
            p
        }
    };
    if n == 2 {
        d[0] = s[0];
        d[1] = s[0];
    } else {
        d[0] = end(s[0], s[1]);
        d[n - 1] = end(s[n - 2], s[n - 3]);
    }
    d
}

/// Value and derivative d/dx at x = (k + w) h of the Hermite cubic through nodes k, k+1
/// with values `y0`, `y1`, node derivatives `d0`, `d1` and spacing `h` (0 ≤ w ≤ 1).
#[inline]
pub fn hermite(y0: f64, y1: f64, d0: f64, d1: f64, h: f64, w: f64) -> (f64, f64) {
    let (w2, w3) = (w * w, w * w * w);
    let h00 = 2.0 * w3 - 3.0 * w2 + 1.0;
    let h10 = w3 - 2.0 * w2 + w;
    let h01 = -2.0 * w3 + 3.0 * w2;
    let h11 = w3 - w2;
    let v = h00 * y0 + h10 * h * d0 + h01 * y1 + h11 * h * d1;
    let dv = ((6.0 * w2 - 6.0 * w) * (y0 - y1)) / h
        + (3.0 * w2 - 4.0 * w + 1.0) * d0
        + (3.0 * w2 - 2.0 * w) * d1;
    (v, dv)
}

/// Value and derivative at offset `x` (in units of the spacing, from node 0) of the
/// Steffen interpolant of `y` with derivatives `d`; clamped to the end nodes outside.
#[inline]
pub fn eval(y: &[f64], d: &[f64], h: f64, x: f64) -> (f64, f64) {
    let n = y.len();
    if x <= 0.0 {
        return (y[0], 0.0);
    }
    if x >= (n - 1) as f64 {
        return (y[n - 1], 0.0);
    }
    let k = (x as usize).min(n - 2);
    hermite(y[k], y[k + 1], d[k], d[k + 1], h, x - k as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_line_and_never_overshoots_a_step() {
        let h = 0.5;
        let line: Vec<f64> = (0..8).map(|k| 2.0 + 3.0 * h * k as f64).collect();
        let d = derivatives(&line, h);
        for &x in &[0.2, 1.5, 3.77, 6.9] {
            let (v, dv) = eval(&line, &d, h, x);
            assert!((v - (2.0 + 3.0 * h * x)).abs() < 1e-12 && (dv - 3.0).abs() < 1e-12);
        }
        let step = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let d = derivatives(&step, h);
        for i in 0..=500 {
            let (v, _) = eval(&step, &d, h, 5.0 * i as f64 / 500.0);
            assert!((0.0..=1.0).contains(&v), "overshoot {v}");
        }
    }
}
