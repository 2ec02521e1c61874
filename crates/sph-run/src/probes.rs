//! The paper's measurements: the mean velocity and pressure profiles across
//! the channel in its central slab, the centre velocity, and its settling.

use crate::sim::Simulation;
use serde::{Deserialize, Serialize};

/// One bin of a profile across the channel.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Bin {
    /// Bin centre across the channel (m).
    pub y: f64,
    /// Mean axial velocity of the particles in the bin (m/s).
    pub u_mean: f64,
    /// Mean pressure (Pa).
    pub p_mean: f64,
    /// Particles in the bin.
    pub count: usize,
}

/// One sample of the time series.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize, PartialEq)]
pub struct Sample {
    /// Simulated time (s).
    pub t: f64,
    /// Wall-clock time since the run started (s).
    pub wall: f64,
    /// Mean axial velocity at the centre of the channel (m/s).
    pub u_centre: f64,
    /// Total kinetic energy (J per metre of depth).
    pub kinetic_energy: f64,
    /// `max |ρ/ρ0 − 1|` at this instant.
    pub max_density_deviation: f64,
}

/// Where the probes look: the slab along the flow (x) and the bins across
/// it (y).
#[derive(Debug, Clone, Copy)]
pub struct Probes {
    x_lo: f64,
    x_hi: f64,
    y_lo: f64,
    y_hi: f64,
    bins: usize,
    centre_lo: f64,
    centre_hi: f64,
    /// The centre of an annulus whose profile is binned over the radius
    /// (`y_lo..y_hi` the radii): the bins then hold the mean azimuthal
    /// velocity, and the centre velocity is that at mid-gap.
    ring: Option<glam::DVec2>,
    /// `ρ0 L²` of a cylinder array's cell: the centre velocity is then the
    /// superficial velocity, the liquid's x momentum over `ρ0 L²`.
    flux: Option<f64>,
}

impl Probes {
    /// Probes of a simulation's scene.
    pub fn new(sim: &Simulation) -> Self {
        let s = &sim.scene;
        let (x0, x1) = (s.domain.min[0], s.domain.max[0]);
        let reference = crate::reference::Analytic::resolved(s, sim.derived.nu);
        let annulus = match reference {
            Some(crate::reference::Analytic::TaylorCouette(tc, c)) => {
                Some((glam::DVec2::from(c), tc.inner, tc.outer))
            }
            _ => None,
        };
        let flux = match reference {
            Some(crate::reference::Analytic::CylinderArray(a)) => {
                Some(s.material.rho0 * a.cell * a.cell)
            }
            _ => None,
        };
        let (y0, y1) = annulus.map_or_else(|| crate::reference::across(s), |a| (a.1, a.2));
        let xc = 0.5 * (x0 + x1);
        let half = 0.5 * s.probes.slab * (x1 - x0);
        let yc = 0.5 * (y0 + y1);
        let band = 0.5 * s.probes.centre_band * (y1 - y0);
        // At least one lattice row on each side of the centreline.
        let band = band.max(0.5 * sim.derived.dx * 1.01);
        Self {
            x_lo: xc - half,
            x_hi: xc + half,
            y_lo: y0,
            y_hi: y1,
            bins: s
                .probes
                .bins
                .unwrap_or(match annulus {
                    // One bin per spacing across the gap.
                    Some(_) => ((y1 - y0) / sim.derived.dx).round() as usize,
                    None => sim.derived.rows,
                })
                .max(1),
            centre_lo: yc - band,
            centre_hi: yc + band,
            ring: annulus.map(|a| a.0),
            flux,
        }
    }

    /// The name of the coordinate the profile is binned over.
    pub fn coordinate(&self) -> &'static str {
        if self.ring.is_some() { "r" } else { "y" }
    }

    /// The profile coordinate of a particle at `x` and its velocity
    /// component along the flow: height and axial velocity across a
    /// channel, radius and azimuthal velocity in an annulus; `None`
    /// outside the central slab.
    #[inline]
    fn coordinate_of(&self, x: glam::DVec2, v: glam::DVec2) -> Option<(f64, f64)> {
        match self.ring {
            Some(c) => {
                let r = x - c;
                let len = r.length();
                (len > 0.0).then(|| (len, r.perp_dot(v) / len))
            }
            None => self.in_slab(x.x).then_some((x.y, v.x)),
        }
    }

    /// Whether `x` lies in the central slab the profiles average over.
    pub fn in_slab(&self, x: f64) -> bool {
        x >= self.x_lo && x <= self.x_hi
    }

    /// The profile across the channel (bins of equal width between the
    /// channel's walls, or over the domain's y extent), in the central slab.
    pub fn profile(&self, sim: &Simulation) -> Vec<Bin> {
        let p = &sim.particles;
        let width = (self.y_hi - self.y_lo) / self.bins as f64;
        let mut sum_u = vec![0.0; self.bins];
        let mut sum_p = vec![0.0; self.bins];
        let mut count = vec![0usize; self.bins];
        for i in 0..p.len() {
            let Some((y, u)) = self.coordinate_of(p.x[i], p.v[i]) else {
                continue;
            };
            if y < self.y_lo || y > self.y_hi {
                continue;
            }
            let b = (((y - self.y_lo) / width) as usize).min(self.bins - 1);
            sum_u[b] += u;
            sum_p[b] += sim.pressure(i);
            count[b] += 1;
        }
        (0..self.bins)
            .map(|b| Bin {
                y: self.y_lo + (b as f64 + 0.5) * width,
                u_mean: if count[b] > 0 {
                    sum_u[b] / count[b] as f64
                } else {
                    f64::NAN
                },
                p_mean: if count[b] > 0 {
                    sum_p[b] / count[b] as f64
                } else {
                    f64::NAN
                },
                count: count[b],
            })
            .collect()
    }

    /// Mean axial velocity of the particles near the centreline of the
    /// slab; in a cylinder array's cell, the superficial velocity
    /// `Σ m_i u_i / (ρ0 L²)`.
    pub fn centre_velocity(&self, sim: &Simulation) -> f64 {
        let p = &sim.particles;
        if let Some(flux) = self.flux {
            return p.m.iter().zip(&p.v).map(|(m, v)| m * v.x).sum::<f64>() / flux;
        }
        let (mut s, mut n) = (0.0, 0usize);
        for i in 0..p.len() {
            if let Some((y, u)) = self.coordinate_of(p.x[i], p.v[i])
                && y >= self.centre_lo
                && y <= self.centre_hi
            {
                s += u;
                n += 1;
            }
        }
        if n == 0 { f64::NAN } else { s / n as f64 }
    }

    /// A time-series sample of the current state.
    pub fn sample(&self, sim: &Simulation, wall: f64) -> Sample {
        Sample {
            t: sim.time,
            wall,
            u_centre: self.centre_velocity(sim),
            kinetic_energy: sim.particles.kinetic_energy(),
            max_density_deviation: sim.extremes.density_dev,
        }
    }
}

/// Samples on each side of the centred moving average that settling is
/// judged on (so the particle noise of the centre velocity, a few percent
/// with a few dozen particles in the band, does not mask the approach).
pub const SMOOTHING_HALF_WIDTH: usize = 4;

/// Settling (`docs/model.md` §6): the first sample after which the centre velocity
/// stays within `band · |u_final|` of its final value. The final value is
/// the extrapolated one where [`extrapolate`] is confident (a clean
/// exponential approach still under way when the run stopped), else the
/// mean over the last tenth of the samples; the signal is judged through a
/// centred moving average of `2·SMOOTHING_HALF_WIDTH + 1` samples. Returns
/// `(simulated, wall)` seconds; `None` when there is no flow to settle, too
/// few samples, or no settling before the last tenth (the 288-particle
/// tube's centre velocity fluctuates by ±3%, more than a 2% band).
pub fn settling(samples: &[Sample], band: f64) -> Option<(f64, f64)> {
    if samples.len() < 3 || samples.iter().any(|s| !s.u_centre.is_finite()) {
        return None;
    }
    let n = samples.len();
    let tail = (n / 10).max(1);
    let u_final = match extrapolate(samples, band) {
        Some(e) => e.u_final,
        None => samples[n - tail..].iter().map(|s| s.u_centre).sum::<f64>() / tail as f64,
    };
    if u_final == 0.0 {
        return None;
    }
    let tol = band * u_final.abs();
    let k = SMOOTHING_HALF_WIDTH;
    let mut first_in = 0;
    for i in 0..n {
        let (lo, hi) = (i.saturating_sub(k), (i + k).min(n - 1));
        let mean = samples[lo..=hi].iter().map(|s| s.u_centre).sum::<f64>() / (hi - lo + 1) as f64;
        if (mean - u_final).abs() > tol {
            first_in = i + 1;
        }
    }
    // A crossing inside the last tenth, the samples that define the final
    // value, is no settling: the signal never stayed in the band before
    // its final stretch (a flow that fluctuates by more than the band).
    if first_in >= n - tail {
        return None;
    }
    let s = samples.get(first_in)?;
    Some((s.t, s.wall))
}

/// The final value of a centre velocity still approaching it, by the
/// geometric extrapolation of three window means.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extrapolation {
    /// The extrapolated final value `m₃ + R`.
    pub u_final: f64,
    /// `R`, the approach still to come after the last window's mean.
    pub remaining: f64,
}

/// Extrapolates the final centre velocity from the second half of the
/// elapsed time, cut into three equal windows with means `m₁, m₂, m₃`. For
/// an exponential approach `u∞ − A e^{−t/τ}` the differences
/// `d₁ = m₂ − m₁`, `d₂ = m₃ − m₂` are in the ratio `r = e^{−w/τ}` (window
/// length `w`), and the approach still to come after `m₃` is
/// `R = d₂ r / (1 − r)` (Aitken's Δ²). Confident, and returned, only when
/// the approach is clean: both differences of one sign, `d₁` at least five
/// times its noise, `r < 0.7` (past the start-up), and the noise of the
/// extrapolated value (propagated from the sample-to-sample scatter,
/// doubled for correlation) under a twentieth of the band, so that the
/// final value is known about as well as the strict test knows it. `None` otherwise (no flow, too few samples,
/// noise, oscillation, a flow that is not converging, or one already
/// settled so far that the differences are noise).
pub fn extrapolate(samples: &[Sample], band: f64) -> Option<Extrapolation> {
    let last = samples.last()?;
    let t0 = 0.5 * last.t;
    let w = (last.t - t0) / 3.0;
    let u: Vec<(f64, f64)> = samples
        .iter()
        .filter(|s| s.t >= t0)
        .map(|s| (s.t, s.u_centre))
        .collect();
    if u.len() < 30 || u.iter().any(|p| !p.1.is_finite()) {
        return None;
    }
    let mean_in = |a: f64, b: f64| -> Option<(f64, usize)> {
        let v: Vec<f64> = u
            .iter()
            .filter(|p| p.0 >= a && (p.0 < b || b >= last.t))
            .map(|p| p.1)
            .collect();
        (v.len() >= 10).then(|| (v.iter().sum::<f64>() / v.len() as f64, v.len()))
    };
    let (m1, n1) = mean_in(t0, t0 + w)?;
    let (m2, n2) = mean_in(t0 + w, t0 + 2.0 * w)?;
    let (m3, n3) = mean_in(t0 + 2.0 * w, last.t)?;
    if m3 == 0.0 {
        return None;
    }
    // Sample scatter from first differences (a slow trend hardly enters).
    let diffs: f64 = u.windows(2).map(|p| (p[1].1 - p[0].1).powi(2)).sum::<f64>();
    let sigma = (diffs / (u.len() - 1) as f64 / 2.0).sqrt();
    let n_min = n1.min(n2).min(n3) as f64;
    // Noise of a window mean (doubled for correlation), of a difference,
    // of the ratio, and of the extrapolated value by propagation.
    let sigma_m = 2.0 * sigma / n_min.sqrt();
    let sigma_d = std::f64::consts::SQRT_2 * sigma_m;
    let (d1, d2) = (m2 - m1, m3 - m2);
    let r = d2 / d1;
    if !(d1 != 0.0 && d2 != 0.0 && d1.abs() > 5.0 * sigma_d && r > 0.0 && r < 0.7) {
        return None;
    }
    let g = r / (1.0 - r);
    let sigma_r = r * ((sigma_d / d1).powi(2) + (sigma_d / d2).powi(2)).sqrt();
    let sigma_u =
        (sigma_m.powi(2) + (g * sigma_d).powi(2) + (d2 * sigma_r / (1.0 - r).powi(2)).powi(2))
            .sqrt();
    if sigma_u >= 0.05 * band * m3.abs() {
        return None;
    }
    let remaining = d2 * r / (1.0 - r);
    Some(Extrapolation {
        u_final: m3 + remaining,
        remaining,
    })
}

/// Whether a run may stop for "until settled". Either of:
/// - over the last third of the elapsed time, cut in three equal parts,
///   the mean centre velocities of consecutive parts differ by less than a
///   tenth of the band. For an exponential approach the differences fall
///   as `e^{−t/τ}`, so once the test passes the remaining distance to the
///   final value is well inside the band (about `8 τ`, twice the 2%
///   settling time). Two differences, not one between halves: a fall
///   after a rise (the 288-particle tube's lattice breaking up at 0.42 s)
///   can balance two half-means on its crest, and did once, but not three
///   consecutive means;
/// - [`extrapolate`] is confident and the approach still to come is under
///   half the band: the velocity is inside the band and its final value is
///   known from the extrapolation (about `5 τ` for a clean exponential).
///
/// Averaging over windows makes both robust to particle noise (tested on
/// the analytic Poiseuille transient, with and without noise). And in
/// either case the smoothed signal must by now be inside the band of the
/// final value ([`settling`] finds a settling time).
pub fn settled_now(samples: &[Sample], band: f64) -> bool {
    settle_test(samples, band) && settling(samples, band).is_some()
}

fn settle_test(samples: &[Sample], band: f64) -> bool {
    if samples.len() < 60 {
        return false;
    }
    let last = samples[samples.len() - 1];
    let t_from = 2.0 / 3.0 * last.t;
    let window: Vec<f64> = samples
        .iter()
        .filter(|s| s.t >= t_from)
        .map(|s| s.u_centre)
        .collect();
    if window.len() < 30 || window.iter().any(|u| !u.is_finite()) {
        return false;
    }
    let third = window.len() / 3;
    let mean = |w: &[f64]| w.iter().sum::<f64>() / w.len() as f64;
    let m1 = mean(&window[..third]);
    let m2 = mean(&window[third..2 * third]);
    let m3 = mean(&window[2 * third..]);
    let tol = 0.1 * band * m3.abs();
    if m3 != 0.0 && (m2 - m1).abs() < tol && (m3 - m2).abs() < tol {
        return true;
    }
    extrapolate(samples, band).is_some_and(|e| e.remaining.abs() < 0.5 * band * e.u_final.abs())
}

/// Least-squares parabola `u ≈ c0 + c1 y + c2 y²` through the points, and
/// the fraction of variance it explains (R²), by QR (`crate::fit`).
pub fn fit_parabola(points: &[(f64, f64)]) -> Option<([f64; 3], f64)> {
    if points.len() < 3 {
        return None;
    }
    // Centre and scale y for conditioning.
    let n = points.len() as f64;
    let ym = points.iter().map(|p| p.0).sum::<f64>() / n;
    let ys = points
        .iter()
        .map(|p| (p.0 - ym).abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    let scaled: Vec<(f64, f64)> = points.iter().map(|&(y, u)| ((y - ym) / ys, u)).collect();
    let coef = crate::fit::least_squares(3, &scaled, |t, phi| {
        phi[0] = 1.0;
        phi[1] = t;
        phi[2] = t * t;
    })?;
    let um = points.iter().map(|p| p.1).sum::<f64>() / n;
    let (mut ss_res, mut ss_tot) = (0.0, 0.0);
    for &(t, u) in &scaled {
        let f = coef[0] + coef[1] * t + coef[2] * t * t;
        ss_res += (u - f).powi(2);
        ss_tot += (u - um).powi(2);
    }
    let r2 = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        1.0
    };
    // Back to the unscaled variable.
    let c2 = coef[2] / (ys * ys);
    let c1 = coef[1] / ys - 2.0 * c2 * ym;
    let c0 = coef[0] - coef[1] * ym / ys + c2 * ym * ym;
    Some(([c0, c1, c2], r2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(t: f64, u: f64) -> Sample {
        Sample {
            t,
            wall: t * 10.0,
            u_centre: u,
            kinetic_energy: 0.0,
            max_density_deviation: 0.0,
        }
    }

    /// Where the stop test first passes on `u(t)` sampled every `dt`, with
    /// noise of relative size `noise` from a fixed sequence; and the settling
    /// time judged on the samples up to there.
    fn stop_and_settle(u: impl Fn(f64) -> f64, dt: f64, noise: f64) -> (f64, f64, f64) {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut samples = Vec::new();
        for k in 0..20_000 {
            let t = k as f64 * dt;
            samples.push(s(t, u(t) * (1.0 + noise * rnd())));
            if settled_now(&samples, 0.02) {
                let (ts, _) = settling(&samples, 0.02).unwrap();
                return (t, ts, u(t));
            }
        }
        panic!("never settled");
    }

    #[test]
    fn the_extrapolated_stop_comes_sooner_and_keeps_the_settling_time() {
        // u = 1 − e^{−t/τ}, sampled 400 times per 10 τ: the 2% settling
        // time is τ ln 50 ≈ 3.91 τ.
        let tau = 0.1;
        let expect = tau * 50f64.ln();
        // Noise uniform within ±noise/2 (standard deviation noise/√12; the
        // tube's centre velocity scatters by 0.05–0.2% at 1,000–3,000
        // particles, 0.6–1% at 300). With little noise the extrapolation
        // stops near 5 τ; with much it waits for the strict test.
        for (noise, latest, error) in [
            (0.0, 5.5, 0.01),
            (0.003, 6.0, 0.01),
            (0.01, 9.0, 0.02),
            (0.03, 9.5, 0.06),
        ] {
            let (stop, ts, u) = stop_and_settle(|t| 1.0 - (-t / tau).exp(), tau / 40.0, noise);
            eprintln!(
                "noise {noise}: stop at {:.2} tau, settling {:.3} tau",
                stop / tau,
                ts / tau
            );
            // Stopped inside the band, before the strict test's ~9 τ, with
            // the settling time within `error` (one sample is 0.6%; with the
            // most noise the smoothed signal itself crosses the band late).
            assert!((u - 1.0).abs() < 0.02, "stopped at u = {u}");
            assert!(
                stop < latest * tau,
                "noise {noise}: stop at {} tau",
                stop / tau
            );
            assert!(
                (ts / expect - 1.0).abs() < error,
                "noise {noise}: {ts} vs {expect}"
            );
        }
        // The strict test alone (no extrapolation) would stop near 9 τ.
        let p = sph_core::analytic::Poiseuille {
            width: 1e-3,
            force: 1e-4,
            nu: 1e-6,
        };
        let t_s = p.settling_time(0.02);
        let (stop, ts, u) = stop_and_settle(|t| p.transient(0.5e-3, t), t_s / 100.0, 0.003);
        eprintln!(
            "Poiseuille: stop at {:.2} t_s, settling {:.4} t_s",
            stop / t_s,
            ts / t_s
        );
        assert!((u / p.peak() - 1.0).abs() < 0.02);
        assert!(stop < 1.5 * t_s, "stop at {} t_s", stop / t_s);
        assert!((ts / t_s - 1.0).abs() < 0.02, "{ts} vs {t_s}");
    }

    #[test]
    fn no_stop_on_a_fall_after_a_rise() {
        // The 288-particle tube once stopped so (under a test on the two
        // halves of the last third): a slow approach with 0.6% particle
        // noise (too noisy to extrapolate), not yet settled, then a last
        // sample 4% down, its lattice breaking up, which pulled the second
        // half-mean level with the first. No fall may stop the run.
        let u = |k: usize| {
            let t = k as f64;
            let wiggle = if k.is_multiple_of(2) { 0.003 } else { -0.003 };
            0.70 + 0.08 * (1.0 - (-t / 40.0).exp()) + wiggle
        };
        let samples: Vec<Sample> = (0..=116).map(|k| s(k as f64, u(k))).collect();
        assert!(!settled_now(&samples, 0.02), "not settled before the fall");
        for k in 0..650 {
            let v = 0.70 + 1e-4 * k as f64;
            let mut with = samples.clone();
            with.push(s(117.0, v));
            assert!(!settled_now(&with, 0.02), "stopped on the fall to {v}");
        }
    }

    #[test]
    fn a_signal_that_fluctuates_more_than_the_band_never_settles() {
        // A fluctuation about 1 of ±3–4% after smoothing, on time scales of
        // 0.1–0.3 s (as the 288-particle tube's centre velocity after its
        // lattice breaks up): no stop, and no settling time.
        let samples: Vec<Sample> = (0..=400)
            .map(|k| {
                let t = k as f64 * 0.01;
                let tau = std::f64::consts::TAU;
                let wobble = 0.03 * (tau * t / 0.13).sin() + 0.03 * (tau * t / 0.31 + 1.0).sin();
                s(t, (1.0 - (-t / 0.1).exp()) * (1.0 + wobble))
            })
            .collect();
        let stop = (60..samples.len()).find(|&n| settled_now(&samples[..n], 0.02));
        assert_eq!(
            stop,
            None,
            "{:?}",
            stop.map(|n| settling(&samples[..n], 0.02))
        );
        assert_eq!(settling(&samples, 0.02), None);
    }

    #[test]
    fn no_extrapolation_from_noise_or_an_oscillation() {
        let flat: Vec<Sample> = (0..200)
            .map(|k| s(k as f64, 1.0 + 1e-3 * ((k * 7919) % 13) as f64))
            .collect();
        assert_eq!(extrapolate(&flat, 0.02), None);
        let ringing: Vec<Sample> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.05;
                s(t, 1.0 + 0.2 * (-t / 3.0).exp() * (2.0 * t).cos())
            })
            .collect();
        assert!(extrapolate(&ringing, 0.02).is_none_or(|e| e.remaining.abs() < 0.01));
    }

    #[test]
    fn settling_of_an_exponential() {
        let tau = 0.1;
        let samples: Vec<Sample> = (0..=1000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                s(t, 1.0 - (-t / tau).exp())
            })
            .collect();
        let (ts, wall) = settling(&samples, 0.02).unwrap();
        // u(1) differs from 1 by e^-10; the 2% crossing is at τ ln 50.
        let expect = tau * 50f64.ln();
        assert!((ts - expect).abs() < 1.5e-3, "{ts} vs {expect}");
        assert!((wall - 10.0 * ts).abs() < 1e-12);
        assert!(settled_now(&samples, 0.02));
        assert!(!settled_now(&samples[..150], 0.02));
        // Wherever the stop test first passes, the signal is already within
        // the band of its final value.
        let first = (60..samples.len())
            .find(|&n| settled_now(&samples[..n], 0.02))
            .unwrap();
        let u = samples[first - 1].u_centre;
        assert!((u - 1.0).abs() < 0.02, "stopped at u = {u}");
        // And on the Poiseuille transient.
        let p = sph_core::analytic::Poiseuille {
            width: 1e-3,
            force: 1e-4,
            nu: 1e-6,
        };
        let series: Vec<Sample> = (0..=2000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                s(t, p.transient(0.5e-3, t))
            })
            .collect();
        let first = (60..series.len())
            .find(|&n| settled_now(&series[..n], 0.02))
            .unwrap();
        let u = series[first - 1].u_centre;
        assert!(
            (u / p.peak() - 1.0).abs() < 0.02,
            "stopped at u/peak = {}",
            u / p.peak()
        );
        let (ts, _) = settling(&series, 0.02).unwrap();
        assert!((ts / p.settling_time(0.02) - 1.0).abs() < 0.01, "{ts}");
    }

    #[test]
    fn parabola_fit_recovers_coefficients() {
        let pts: Vec<(f64, f64)> = (0..20)
            .map(|k| {
                let y = 1e-3 * k as f64 / 19.0;
                (y, 3.0 + 2e3 * y - 4e6 * y * y)
            })
            .collect();
        let (c, r2) = fit_parabola(&pts).unwrap();
        assert!(
            (c[0] - 3.0).abs() < 1e-9 && (c[1] - 2e3).abs() < 1e-6 && (c[2] + 4e6).abs() < 1e-3
        );
        assert!((r2 - 1.0).abs() < 1e-12);
    }
}

/// Errors against the analytic reference, taken at each particle's own
/// position (the binned profile is for the plots).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceErrors {
    /// `velocity` (the axial velocity of a channel flow) or `pressure`
    /// (hydrostatic).
    pub quantity: String,
    /// Simulated time the analytic solution is taken at (its transient).
    pub time: f64,
    /// Particles compared: those in the probes' slab (channel flows), or
    /// those more than two smoothing lengths below the free surface
    /// (hydrostatic, where the kernel is truncated).
    pub particles: usize,
    /// The steady scale: the largest steady `|u|` across the channel (m/s;
    /// the Poiseuille peak `F L²/(8ν)`, the faster wall's speed in Couette
    /// flow), or `ρ0 g H` at the floor (Pa).
    pub scale: f64,
    /// `sqrt(mean_i (q_i − q_ref(x_i, t))²) / scale`.
    pub l2: f64,
    /// `max_i |q_i − q_ref(x_i, t)| / scale`.
    pub max: f64,
    /// The scale at this time: the largest `|u_ref(·, t)|` across the
    /// channel, the centreline velocity `U(t)` of Poiseuille flow (the
    /// convention of Morris et al. 1997 for transient errors); the steady
    /// scale for the hydrostatic reference.
    pub scale_at_time: f64,
    /// [`Self::l2`] normalised by [`Self::scale_at_time`] instead.
    pub l2_at_time: f64,
    /// [`Self::max`] normalised by [`Self::scale_at_time`] instead.
    pub max_at_time: f64,
}

/// The walls' loads at one sample time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WallSample {
    /// Simulated time (s).
    pub t: f64,
    /// The loads at this instant, in their two parts.
    pub loads: crate::sim::WallLoads,
    /// The loads integrated from the run's start to this time, in the same
    /// two parts ([`crate::Simulation::wall_impulses`]).
    pub impulses: crate::sim::WallLoads,
}
