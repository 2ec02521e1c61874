//! The two pair stages of an evaluation on the particle arrays: the
//! density with the equation of state, and the forces with the closing
//! kick (`sph_core::fused`), each for the scene's density scheme.

use crate::scene::DensityMode;
use glam::DVec2;
use sph_core::forces::Fields;
use sph_core::fused::{self, DensityMaxima, ForceMaxima, PairPass};
use sph_core::walls::{AnyWallModel, Setting, WallTerm};
use sph_core::{EquationOfState, Kernel, PairViscosity, Particles};

/// What a pair stage reads besides the particles: the kernel, the force
/// pass's viscous term, the wall model and where the walls are.
#[derive(Clone, Copy)]
pub(crate) struct PairInputs<'a, K, V> {
    /// Smoothing kernel.
    pub(crate) kernel: &'a K,
    /// The force pass's viscous term.
    pub(crate) viscosity: &'a V,
    /// The wall model, whose term joins the sums.
    pub(crate) model: &'a AnyWallModel,
    /// The list, domain, body force and equation of state.
    pub(crate) setting: Setting<'a>,
}

/// The fused passes' inputs (`sph_core::fused::PairPass`) with the wall
/// term `wall`.
fn pair_pass<'a, K, V, W>(i: &PairInputs<'a, K, V>, wall: &'a W) -> PairPass<'a, K, V, W> {
    PairPass {
        kernel: i.kernel,
        viscosity: i.viscosity,
        wall,
        list: i.setting.list,
        domain: i.setting.domain,
    }
}

/// How an evaluation takes the density: the scene's scheme, and whether
/// one pair pass gives both rates (continuity density under Heun).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct DensityScheme {
    /// Summation (8) or continuity (10).
    pub(crate) mode: DensityMode,
    /// Whether the density and force rates come from one pass.
    pub(crate) one_pass: bool,
}

/// The density of every particle and the equation of state there: the
/// summation (8), the continuity drift (10) under Verlet, or under Heun
/// the density predicted to the step's end (its rate then comes with the
/// forces). `half` is the half step.
pub(crate) fn density<K: Kernel, V: PairViscosity>(
    inputs: PairInputs<'_, K, V>,
    scheme: DensityScheme,
    p: &mut Particles,
    half: f64,
) -> DensityMaxima {
    let eos = inputs.setting.eos;
    let Particles {
        x,
        v,
        m,
        rho,
        rho_eval,
        drho,
        c,
        inv_rho,
        pr2,
        ..
    } = p;
    // `v` is `v^{n+½}` here: the closing kick comes in the force pass.
    let (x, v_half, m) = (&*x, &*v, &*m);
    let out = fused::PressureOut { c, inv_rho, pr2 };
    match scheme.mode {
        DensityMode::Continuity if scheme.one_pass => {
            fused::predicted_pressure(rho, drho, eos, half, rho_eval, out)
        }
        DensityMode::Continuity => {
            let (k, v, s) = (inputs.kernel, inputs.viscosity, inputs.setting);
            let dm = super::with_wall_term!(inputs.model, s, k, v, x, m, |term| {
                let density = fused::DensityOut { drho, rho };
                let pass = pair_pass(&inputs, term);
                fused::continuity_and_pressure(pass, (x, v_half, m), eos, half, density, out)
            });
            rho_eval.copy_from_slice(rho);
            dm
        }
        DensityMode::Summation => {
            let (k, v, s) = (inputs.kernel, inputs.viscosity, inputs.setting);
            let dm = super::with_wall_term!(inputs.model, s, k, v, x, m, |term| {
                let pass = pair_pass(&inputs, term);
                fused::summation_and_pressure(pass, (x, m), eos, rho_eval, out)
            });
            rho.copy_from_slice(rho_eval);
            dm
        }
    }
}

/// The momentum equation (13) with the body force and the per-particle
/// contact accelerations `contact` (empty without walls), and the closing
/// kick; under Heun the continuity rate (10) and the density's kick from
/// the same pass. Where `wall_out` is given, each particle's acceleration
/// from the wall model's term alone is written there. Returns the force
/// maxima and the largest density deviation after the step
/// (`density_dev`, the density pass's, unless this pass kicks the
/// density).
pub(crate) fn forces<K: Kernel, V: PairViscosity>(
    inputs: PairInputs<'_, K, V>,
    scheme: DensityScheme,
    (p, tensors): (&mut Particles, [&[f64]; 3]),
    (contact, wall_out): (&[DVec2], Option<&mut [DVec2]>),
    (half, density_dev): (f64, f64),
) -> (ForceMaxima, f64) {
    let (body_force, rho0) = (inputs.setting.body_force, inputs.setting.eos.rho0());
    let Particles {
        x,
        v,
        v_eval,
        a,
        rho,
        rho_eval,
        drho,
        inv_rho,
        pr2,
        c,
        m,
        ..
    } = p;
    let (x, m) = (&*x, &*m);
    let f = Fields {
        x,
        v: v_eval,
        rho: rho_eval,
        inv_rho,
        pr2,
        c,
        m,
        lap: tensors,
    };
    let kick = fused::KickOut {
        a,
        v,
        wall: wall_out,
    };
    let density = fused::DensityOut { drho, rho };
    // Each forcing its own monomorphised pass: without walls the contact
    // costs nothing.
    let (k, v, s) = (inputs.kernel, inputs.viscosity, inputs.setting);
    let one_pass = scheme.one_pass;
    super::with_wall_term!(inputs.model, s, k, v, x, m, |term| {
        let pass = pair_pass(&inputs, term);
        let rates = (rho0, half, density_dev);
        if contact.is_empty() {
            let forcing = fused::Forcing {
                body_force,
                extra: |_: usize| DVec2::ZERO,
            };
            with_forcing(pass, one_pass, f, forcing, rates, density, kick)
        } else {
            let forcing = fused::Forcing {
                body_force,
                extra: |i: usize| contact[i],
            };
            with_forcing(pass, one_pass, f, forcing, rates, density, kick)
        }
    })
}

/// [`forces`] with the forcing `forcing`.
fn with_forcing<K, V, W, E>(
    pass: PairPass<'_, K, V, W>,
    one_pass: bool,
    f: Fields<'_>,
    forcing: fused::Forcing<E>,
    (rho0, half, density_dev): (f64, f64, f64),
    density: fused::DensityOut<'_>,
    kick: fused::KickOut<'_>,
) -> (ForceMaxima, f64)
where
    K: Kernel,
    V: PairViscosity,
    W: WallTerm,
    E: Fn(usize) -> DVec2 + Sync + Send,
{
    if one_pass {
        fused::continuity_forces_and_kick(pass, f, forcing, rho0, half, density, kick)
    } else {
        (
            fused::forces_and_kick(pass, f, forcing, half, kick),
            density_dev,
        )
    }
}
