//! The final state's profiles across the channel (or the gap of an
//! annulus): the mean velocity and pressure in bins, the parabola fitted to
//! a channel's, the errors against the reference at every particle.

use super::{End, Observer};
use crate::output;
use crate::probes::{self, Bin, Probes};
use crate::reference::Analytic;
use crate::run::summary::{ProfileFit, Summary};
use crate::sim::Simulation;
use crate::writer::{WriteError, Writer};

/// The velocity profile, `y,u_mean,count[,u_analytic]`.
pub(crate) const PROFILE: &str = "profile.csv";
/// The pressure profile, `y,p_mean,count[,p_analytic]`.
pub(crate) const PRESSURE: &str = "pressure.csv";
/// Both profiles against the reference.
pub(crate) const PROFILE_SVG: &str = "profile.svg";
/// The files this observer writes.
pub(crate) const FILES: &[&str] = &[PROFILE, PRESSURE, PROFILE_SVG];

/// The final profiles.
pub(crate) struct Profile {
    probes: Probes,
    reference: Option<Analytic>,
    /// The bins at the end (none for a failed run).
    bins: Vec<Bin>,
}

impl Profile {
    /// The profiles of a run of `sim`.
    pub(crate) fn new(sim: &Simulation, reference: Option<Analytic>) -> Self {
        Self {
            probes: Probes::new(sim),
            reference,
            bins: Vec::new(),
        }
    }
}

fn fit(bins: &[Bin]) -> Option<ProfileFit> {
    let pts: Vec<(f64, f64)> = bins
        .iter()
        .filter(|b| b.u_mean.is_finite())
        .map(|b| (b.y, b.u_mean))
        .collect();
    let (c, r2) = probes::fit_parabola(&pts)?;
    let n = bins.len();
    let umax = pts.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    let mut asym: f64 = 0.0;
    for b in 0..n / 2 {
        let (u, v) = (bins[b].u_mean, bins[n - 1 - b].u_mean);
        if u.is_finite() && v.is_finite() {
            asym = asym.max((u - v).abs());
        }
    }
    Some(ProfileFit {
        coefficients: c,
        r_squared: r2,
        asymmetry: if umax > 0.0 { asym / umax } else { 0.0 },
        vertex_y: if c[2] != 0.0 {
            -c[1] / (2.0 * c[2])
        } else {
            f64::NAN
        },
    })
}

/// Standard deviation over mean of the bins' particle counts; `None`
/// without bins or particles.
fn count_spread(bins: &[Bin]) -> Option<f64> {
    let n = bins.len() as f64;
    let mean = bins.iter().map(|b| b.count as f64).sum::<f64>() / n;
    (mean > 0.0).then(|| {
        let var = bins
            .iter()
            .map(|b| (b.count as f64 - mean).powi(2))
            .sum::<f64>()
            / n;
        var.sqrt() / mean
    })
}

impl Observer for Profile {
    fn name(&self) -> &'static str {
        "profile"
    }

    fn finish(&mut self, sim: &Simulation, end: &End<'_>, summary: &mut Summary) {
        if end.failed {
            return;
        }
        let bins = self.probes.profile(sim);
        let reference = self.reference;
        // A parabola describes a channel's profile only.
        summary.profile_fit = fit(&bins).filter(|_| reference.is_none_or(|r| r.is_channel()));
        summary.peak_velocity = bins
            .iter()
            .map(|b| b.u_mean)
            .filter(|u| u.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        let scene = &sim.scene;
        let (channel, force) = (sim.derived.channel_width, scene.body_force[0]);
        let driven = !scene.domain.periodic[1] && scene.domain.periodic[0] && force != 0.0;
        let peak = summary.peak_velocity;
        summary.implied_nu =
            (driven && peak > 0.0).then(|| force * channel * channel / (8.0 * peak));
        let wall_bins: Vec<f64> = [bins.first(), bins.last()]
            .into_iter()
            .flatten()
            .map(|b| b.u_mean)
            .filter(|u| u.is_finite())
            .collect();
        summary.wall_slip_velocity = (driven && !wall_bins.is_empty())
            .then(|| wall_bins.iter().sum::<f64>() / wall_bins.len() as f64);
        summary.bin_count_spread = count_spread(&bins);
        summary.reference_errors = reference
            .filter(|r| r.has_field())
            .map(|r| super::errors::errors_against(sim, r, &self.probes));
        self.bins = bins;
    }

    fn write(&self, sim: &Simulation, _: &Summary, out: &Writer) -> Result<(), WriteError> {
        if self.bins.is_empty() {
            return Ok(());
        }
        let (bins, coord) = (&self.bins[..], self.probes.coordinate());
        let t_end = sim.time;
        let flow = self.reference.filter(|r| r.has_profile());
        let steady = flow.map(|r| move |y: f64| r.profile_velocity(y, t_end).unwrap_or(f64::NAN));
        let analytic = steady.as_ref().map(|f| f as &dyn Fn(f64) -> f64);
        let hydro = (self.reference)
            .filter(|r| r.pressure(0.0).is_some())
            .map(|r| move |y: f64| r.pressure(y).unwrap_or(f64::NAN));
        let analytic_p = hydro.as_ref().map(|f| f as &dyn Fn(f64) -> f64);
        out.put(
            PROFILE,
            output::profile_csv(bins, analytic, coord).as_bytes(),
        )?;
        out.put(
            PRESSURE,
            output::pressure_csv(bins, analytic_p, coord).as_bytes(),
        )?;
        let scene = &sim.scene;
        if scene.output.plots {
            let radial = coord == "r";
            let title = format!(
                "{}: profiles across the {}, N = {}, t = {} s",
                scene.name,
                if radial { "gap" } else { "channel" },
                sim.derived.particles,
                crate::plots::log_tick(sim.time)
            );
            let svg = crate::plots::profile_svg(bins, analytic, analytic_p, radial, &title)
                .map_err(|e| WriteError::at(&out.path(PROFILE_SVG), e))?;
            out.put(PROFILE_SVG, svg.as_bytes())?;
        }
        Ok(())
    }
}
