//! The minimisers the calibration fits with: Brent's method in one
//! parameter, Nelder–Mead in several, and the power law of the fitted α.

/// A memo of `f` by the bits of its argument: Brent and the bracket may
/// ask for a point twice.
struct Memo<'a, F: FnMut(f64) -> Result<f64, String>> {
    f: &'a mut F,
    seen: Vec<(u64, f64)>,
    evals: usize,
}

impl<F: FnMut(f64) -> Result<f64, String>> Memo<'_, F> {
    fn at(&mut self, x: f64) -> Result<f64, String> {
        if let Some(&(_, v)) = self.seen.iter().find(|(b, _)| *b == x.to_bits()) {
            return Ok(v);
        }
        let v = (self.f)(x)?;
        self.evals += 1;
        self.seen.push((x.to_bits(), v));
        Ok(v)
    }
}

/// Minimises `f` from `x0`: a downhill bracket with steps growing by the
/// golden ratio from `step`, then Brent's method until the minimum is
/// known within `±xtol`, `f` is below `ftol`, or `max_evals` evaluations
/// were made. Returns whether it stopped on a tolerance.
pub fn brent_minimise(
    f: &mut impl FnMut(f64) -> Result<f64, String>,
    x0: f64,
    step: f64,
    xtol: f64,
    ftol: f64,
    max_evals: usize,
) -> Result<bool, String> {
    const GOLD: f64 = 1.618_033_988_749_895;
    const CGOLD: f64 = 0.381_966_011_250_105;
    let mut m = Memo {
        f,
        seen: Vec::new(),
        evals: 0,
    };
    let (mut a, mut fa) = (x0, m.at(x0)?);
    if fa <= ftol {
        return Ok(true);
    }
    let (mut b, mut fb) = (x0 + step, m.at(x0 + step)?);
    if fb > fa {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    // Downhill from a through b until f rises at c.
    let mut c = b + GOLD * (b - a);
    let mut fc = m.at(c)?;
    while fc < fb {
        if fb <= ftol {
            return Ok(true);
        }
        if m.evals >= max_evals {
            return Ok(false);
        }
        a = b;
        (b, fb) = (c, fc);
        c = b + GOLD * (b - a);
        fc = m.at(c)?;
    }
    let (mut lo, mut hi) = if a < c { (a, c) } else { (c, a) };
    let (mut x, mut fx) = (b, fb);
    let (mut w, mut fw) = (b, fb);
    let (mut v, mut fv) = (b, fb);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    let tol1 = 0.5 * xtol;
    loop {
        let xm = 0.5 * (lo + hi);
        if (x - xm).abs() <= 2.0 * tol1 - 0.5 * (hi - lo) || fx <= ftol {
            return Ok(true);
        }
        if m.evals >= max_evals {
            return Ok(false);
        }
        let golden = |x: f64| if x >= xm { lo - x } else { hi - x };
        if e.abs() > tol1 {
            // A parabola through x, w and v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_prev = e;
            e = d;
            if !p.is_finite()
                || p.abs() >= (0.5 * q * e_prev).abs()
                || p <= q * (lo - x)
                || p >= q * (hi - x)
            {
                e = golden(x);
                d = CGOLD * e;
            } else {
                d = p / q;
                let u = x + d;
                if u - lo < 2.0 * tol1 || hi - u < 2.0 * tol1 {
                    d = tol1.copysign(xm - x);
                }
            }
        } else {
            e = golden(x);
            d = CGOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = m.at(u)?;
        if fu <= fx {
            if u >= x {
                lo = x;
            } else {
                hi = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                lo = u;
            } else {
                hi = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
}

/// Minimises `f` over several variables by the Nelder–Mead simplex from
/// `x0` (first simplex: `x0` and `x0 + step e_k`), until every vertex is
/// within `xtol` of the best in every coordinate, the best is below
/// `ftol`, or `max_evals` evaluations were made. Returns whether it
/// stopped on a tolerance.
pub fn nelder_mead(
    f: &mut impl FnMut(&[f64]) -> Result<f64, String>,
    x0: &[f64],
    step: f64,
    xtol: f64,
    ftol: f64,
    max_evals: usize,
) -> Result<bool, String> {
    let n = x0.len();
    let mut evals = 0;
    let mut eval = |x: &[f64], evals: &mut usize| {
        *evals += 1;
        f(x)
    };
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    let fx0 = eval(x0, &mut evals)?;
    simplex.push((x0.to_vec(), fx0));
    for k in 0..n {
        let mut x = x0.to_vec();
        x[k] += step;
        let fx = eval(&x, &mut evals)?;
        simplex.push((x, fx));
    }
    loop {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let best = simplex[0].clone();
        let size = simplex
            .iter()
            .flat_map(|(x, _)| x.iter().zip(&best.0).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if best.1 <= ftol || size <= xtol {
            return Ok(true);
        }
        if evals >= max_evals {
            return Ok(false);
        }
        let worst = simplex[n].clone();
        let centroid: Vec<f64> = (0..n)
            .map(|k| simplex[..n].iter().map(|(x, _)| x[k]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            centroid
                .iter()
                .zip(&worst.0)
                .map(|(c, w)| c + t * (c - w))
                .collect()
        };
        let xr = along(1.0);
        let fr = eval(&xr, &mut evals)?;
        if fr < best.1 {
            let xe = along(2.0);
            let fe = eval(&xe, &mut evals)?;
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            let (xc, fc) = if fr < worst.1 {
                let xc = along(0.5);
                let fc = eval(&xc, &mut evals)?;
                (xc, fc)
            } else {
                let xc = along(-0.5);
                let fc = eval(&xc, &mut evals)?;
                (xc, fc)
            };
            if fc < worst.1.min(fr) {
                simplex[n] = (xc, fc);
            } else {
                // Shrink towards the best.
                for vertex in simplex.iter_mut().skip(1) {
                    let x: Vec<f64> = vertex
                        .0
                        .iter()
                        .zip(&best.0)
                        .map(|(x, b)| b + 0.5 * (x - b))
                        .collect();
                    let fx = eval(&x, &mut evals)?;
                    *vertex = (x, fx);
                }
            }
        }
    }
}

/// `(a, b)` of `y = a x^b` by least squares in logarithms (at least two
/// points with positive coordinates).
pub fn power_law(pts: &[(f64, f64)]) -> Option<(f64, f64)> {
    let logs: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
        .map(|p| (p.0.ln(), p.1.ln()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let n = logs.len() as f64;
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = sxy / sxx;
    Some(((my - b * mx).exp(), b))
}
