//! Range and consistency checks of a scene; each failure names its field.

use crate::fields::{Check, fail, finite, non_negative, positive};
use crate::scene::*;
use sph_core::EquationOfState;

fn point(field: &str, p: [f64; 2]) -> Check {
    finite(&format!("{field}[0]"), p[0])?;
    finite(&format!("{field}[1]"), p[1])
}

fn rect(field: &str, min: [f64; 2], max: [f64; 2]) -> Check {
    point(&format!("{field}.min"), min)?;
    point(&format!("{field}.max"), max)?;
    for (axis, name) in ["x", "y"].iter().enumerate() {
        if max[axis] <= min[axis] {
            return fail(
                format!("{field}.max"),
                format!(
                    "must exceed min along {name} (got width {} m)",
                    max[axis] - min[axis]
                ),
            );
        }
    }
    Ok(())
}

/// A fluid or `subtract` region: finite, of positive size, and inside the
/// domain.
fn region(f: &str, r: &Region, d: &DomainSpec, tol: f64) -> Check {
    match r {
        Region::Rect { min, max } => rect(f, *min, *max)?,
        Region::Circle { center, radius } => {
            point(&format!("{f}.center"), *center)?;
            positive(&format!("{f}.radius"), *radius)?;
        }
        Region::Polygon { vertices } => {
            for (k, v) in vertices.iter().enumerate() {
                point(&format!("{f}.vertices[{k}]"), *v)?;
            }
            let verts = vertices.iter().map(|v| glam::DVec2::from(*v)).collect();
            sph_boundary::Polygon::new(verts, true)
                .map_err(|e| FieldError::new(format!("{f}.vertices"), e.to_string()))?;
        }
    }
    let (lo, hi) = r.bounds();
    for axis in 0..2 {
        if !(hi[axis] - lo[axis]).is_finite() {
            return fail(f, "its extent overflows to infinity");
        }
        if lo[axis] < d.min[axis] - tol || hi[axis] > d.max[axis] + tol {
            return fail(
                f,
                format!(
                    "region with bounds [{lo:?}, {hi:?}] extends outside the domain [{:?}, {:?}]",
                    d.min, d.max
                ),
            );
        }
    }
    Ok(())
}

/// Whether two rectangles overlap by more than `tol` along both axes (other
/// shapes are checked site by site once the lattice is built).
fn overlap(a: &Region, b: &Region, tol: f64) -> bool {
    let (Region::Rect { min: a0, max: a1 }, Region::Rect { min: b0, max: b1 }) = (a, b) else {
        return false;
    };
    let w = a1[0].min(b1[0]) - a0[0].max(b0[0]);
    let h = a1[1].min(b1[1]) - a0[1].max(b0[1]);
    w > tol && h > tol
}

/// The regions' lattices at spacing `dx` must be within the particle limit
/// before they are built.
fn lattice_total(s: &Scene, dx: f64) -> Check {
    let total = crate::fill::lattice_counts(s, dx)
        .iter()
        .map(|(a, b)| a.saturating_mul(*b))
        .fold(0u128, u128::saturating_add);
    if total > MAX_PARTICLES as u128 {
        return fail(
            "fluid",
            format!(
                "the regions' lattices hold {total} particles, more than the {MAX_PARTICLES} a run accepts (each region gets at least one row and one column)"
            ),
        );
    }
    check_count("fluid", total as usize)
}

/// Most fluid particles a run accepts, whatever the memory.
pub const MAX_PARTICLES: usize = 50_000_000;

/// Bytes one particle costs in a run, all arrays and the neighbour list
/// with its usual ~20 neighbours included (a generous estimate).
pub const BYTES_PER_PARTICLE: usize = 400;

/// Memory this machine has available, from `/proc/meminfo` (None elsewhere).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    let machine = kb * 1024;
    // A cgroup (v2) limit on the process binds before the machine does.
    let cgroup = std::fs::read_to_string("/proc/self/cgroup")
        .ok()
        .and_then(|c| {
            let path = c.lines().find_map(|l| l.strip_prefix("0::"))?.to_string();
            let base = format!("/sys/fs/cgroup{path}");
            let max: u64 = std::fs::read_to_string(format!("{base}/memory.max"))
                .ok()?
                .trim()
                .parse()
                .ok()?;
            let used: u64 = std::fs::read_to_string(format!("{base}/memory.current"))
                .ok()
                .and_then(|u| u.trim().parse().ok())
                .unwrap_or(0);
            Some(max.saturating_sub(used))
        });
    Some(cgroup.map_or(machine, |c| c.min(machine)))
}

/// The largest `probes.bins` a scene may ask for.
pub const MAX_BINS: usize = 1_000_000;

/// The scene name must be a plain file name: it names the default output
/// folder `out/<name>/`.
fn file_name(field: &str, name: &str) -> Check {
    let bad = name.is_empty()
        || name == "."
        || name == ".."
        || name.len() > 200
        || name
            .chars()
            .any(|c| c == '/' || c == '\\' || c.is_control());
    if bad {
        return fail(
            field,
            format!(
                "must be a plain file name (no `/`, `\\`, `..` or control characters, at most 200 bytes), got {name:?}"
            ),
        );
    }
    Ok(())
}

/// Validates a whole scene: each part in turn, the first problem found
/// returned.
pub fn validate(s: &Scene) -> Check {
    domain_and_resolution(s)?;
    material_and_physics(s)?;
    walls_and_time(s)?;
    probes_and_output(s)?;
    let dx = crate::fill::nominal_spacing(s);
    let support = s.h_over_dx * dx * s.kernel.support_factor();
    crate::open::resolve(s, [dx, dx], support)?;
    // The reference must fit the scene's own walls and force.
    crate::reference::Analytic::of(s, 1.0)?;
    geometry(s)?;
    Ok(())
}

/// The name, the domain, the fluid regions and the resolution.
fn domain_and_resolution(s: &Scene) -> Check {
    file_name("name", &s.name)?;
    let d = &s.domain;
    rect("domain", d.min, d.max)?;
    for axis in 0..2 {
        if !(d.max[axis] - d.min[axis]).is_finite() {
            return fail("domain", "its extent overflows to infinity");
        }
    }
    if s.fluid.is_empty() {
        return fail("fluid", "needs at least one region of fluid");
    }
    let tol = 1e-9 * (d.max[0] - d.min[0]).max(d.max[1] - d.min[1]);
    for (i, r) in s.fluid.iter().enumerate() {
        region(&format!("fluid[{i}]"), r, d, tol)?;
    }
    for (i, r) in s.subtract.iter().enumerate() {
        region(&format!("subtract[{i}]"), r, d, tol)?;
    }
    match s.resolution {
        Resolution::Particles(n) => {
            if n == 0 {
                return fail("resolution", "the particle count must be at least 1");
            }
            check_count("resolution", n)?;
        }
        Resolution::Spacing(dx) => {
            positive("resolution", dx)?;
            let area: f64 = s.fluid.iter().map(Region::area).sum();
            let n = area / (dx * dx);
            if n > MAX_PARTICLES as f64 {
                check_count("resolution", MAX_PARTICLES + 1)?;
            }
            check_count("resolution", n.round() as usize)?;
        }
    }
    // The lattice as it will be built: every region gets at least a row
    // and a column, so tiny or many regions can hold more than asked.
    lattice_total(s, crate::fill::nominal_spacing(s))?;
    for (j, b) in s.fluid.iter().enumerate() {
        for (i, a) in s.fluid[..j].iter().enumerate() {
            if overlap(a, b, tol) {
                return fail(
                    format!("fluid[{j}]"),
                    format!("overlaps fluid[{i}]: the liquid there would be counted twice"),
                );
            }
        }
    }
    Ok(())
}

/// The material, the viscosity, shifting, diffusion, the kernel, the body
/// force and the neighbour list's reach.
fn material_and_physics(s: &Scene) -> Check {
    let d = &s.domain;
    let m = &s.material;
    positive("material.rho0", m.rho0)?;
    positive("material.sound_speed", m.sound_speed)?;
    finite("material.gamma", m.gamma)?;
    if m.gamma < 1.0 {
        return fail(
            "material.gamma",
            format!("must be at least 1, got {}", m.gamma),
        );
    }
    non_negative("material.background_pressure", m.background_pressure)?;
    s.viscosity.check()?;
    let filled = matches!(s.wall_model, WallModelKind::Mirror | WallModelKind::Dummy);
    if s.viscosity.per_particle() && !s.walls.is_empty() && !filled {
        return fail(
            "viscosity.normalisation",
            format!(
                "normalisation particle measures each particle's neighbourhood with the walls' stand-ins, and wall_model {} puts none behind the walls: choose wall_model mirror or dummy, or normalisation lattice",
                s.wall_model.name()
            ),
        );
    }
    if let Some(sph_core::shifting::Shifting { law, max_shift, .. }) = s.particle_shifting.law() {
        match law {
            sph_core::shifting::Law::Fickian { coefficient } => {
                positive("particle_shifting.coefficient", coefficient)?
            }
            sph_core::shifting::Law::Background { pressure } => {
                positive("particle_shifting.pressure", pressure)?
            }
        }
        positive("particle_shifting.max_shift", max_shift)?;
        if max_shift > 0.5 {
            return fail(
                "particle_shifting.max_shift",
                format!("must be at most 0.5 spacings per step, got {max_shift}"),
            );
        }
    }
    if let DiffusionSpec::Molteni { delta } = s.density_diffusion {
        positive("density_diffusion.delta", delta)?;
        if delta > 1.0 {
            return fail(
                "density_diffusion.delta",
                format!("must be at most 1 (0.1 is usual), got {delta}"),
            );
        }
        if s.density != DensityMode::Continuity {
            return fail(
                "density_diffusion",
                "acts on the continuity equation; with density: summation the density is recomputed every step (set density: continuity or density_diffusion: none)",
            );
        }
    }
    finite("h_over_dx", s.h_over_dx)?;
    let (lo, hi) = s.kernel.h_over_dx_range();
    if s.h_over_dx < lo || s.h_over_dx > hi {
        return fail(
            "h_over_dx",
            format!(
                "{} is outside [{lo}, {hi}], where the {} kernel's lattice sum stays within 1% of one",
                s.h_over_dx,
                s.kernel.name()
            ),
        );
    }
    point("body_force", s.body_force)?;
    // The list radius must fit twice into every periodic length (minimum
    // image): with the lattice spacing this scene implies.
    let dx = crate::fill::nominal_spacing(s);
    let reach = s.h_over_dx * dx * s.kernel.support_factor() * (1.0 + s.neighbor_skin.max(0.0));
    for (axis, name) in ["x", "y"].iter().enumerate() {
        let len = d.max[axis] - d.min[axis];
        if d.periodic[axis] && len < 2.0 * reach {
            return fail(
                "domain",
                format!(
                    "the periodic {name} length {len} m is shorter than twice the neighbour radius {reach:.3e} m: use more particles or a longer domain"
                ),
            );
        }
    }
    non_negative("neighbor_skin", s.neighbor_skin)?;
    if s.neighbor_skin > 1.0 {
        return fail(
            "neighbor_skin",
            format!(
                "must be at most 1 (a fraction of the support), got {}",
                s.neighbor_skin
            ),
        );
    }
    Ok(())
}

/// The walls, time and the step's schemes.
fn walls_and_time(s: &Scene) -> Check {
    let d = &s.domain;
    for (i, w) in s.walls.iter().enumerate() {
        wall(&format!("walls[{i}]"), w)?;
        if s.wall_model == WallModelKind::SemiAnalytic
            && matches!(w.shape, ShapeSpec::Polyline { .. })
        {
            return fail(
                format!("walls[{i}].shape"),
                "a polyline has no solid behind it, and wall_model semi_analytic integrates the kernel over a wall's solid: give the wall as a polygon (the solid it bounds) or choose another wall_model".to_string(),
            );
        }
    }
    for (axis, name) in ["x", "y"].iter().enumerate() {
        let opened = s.open_boundaries.iter().any(|o| o.side.axis() == axis);
        if !d.periodic[axis] && !opened && !s.walls.iter().any(|w| bounds_axis(w, axis)) {
            return fail(
                "walls",
                format!(
                    "the {name} axis is not periodic and no wall bounds the fluid along it: add a wall or make domain.periodic[{axis}] true"
                ),
            );
        }
    }
    let t = &s.time;
    positive("time.end", t.end)?;
    finite("time.settle_band", t.settle_band)?;
    if !(t.settle_band > 0.0 && t.settle_band < 1.0) {
        return fail(
            "time.settle_band",
            format!("must lie in (0, 1), got {}", t.settle_band),
        );
    }
    if s.viscous_scheme != ViscousScheme::Explicit && s.viscosity.laminar_nu().is_none() {
        return fail(
            "viscous_scheme",
            format!(
                "`{}` integrates the laminar viscosity implicitly; this scene's viscosity is artificial (use `explicit`, or `viscosity: laminar(nu: ...)`)",
                s.viscous_scheme.name()
            ),
        );
    }
    if s.integrator == Integrator::Heun && s.density != DensityMode::Continuity {
        return fail(
            "integrator",
            "`heun` predicts the continuity density; with summation density the density follows from the positions (use `verlet`, or `density: continuity`)",
        );
    }
    positive("timestep.cfl", s.timestep.cfl)?;
    positive("timestep.viscous", s.timestep.viscous)?;
    positive("timestep.force", s.timestep.force)?;
    positive("timestep.contact", s.timestep.contact)?;
    Ok(())
}

/// The probes, the watchdog and the outputs.
fn probes_and_output(s: &Scene) -> Check {
    let p = &s.probes;
    if p.bins == Some(0) {
        return fail("probes.bins", "must be at least 1");
    }
    if let Some(b) = p.bins
        && b > MAX_BINS
    {
        return fail(
            "probes.bins",
            format!("{b} bins is more than the {MAX_BINS} a profile accepts"),
        );
    }
    fraction("probes.slab", p.slab)?;
    fraction("probes.centre_band", p.centre_band)?;
    if let Some(dt) = p.sample_interval {
        positive("probes.sample_interval", dt)?;
    }
    for (k, &t) in p.error_times.iter().enumerate() {
        let field = format!("probes.error_times[{k}]");
        positive(&field, t)?;
        if k > 0 && t <= p.error_times[k - 1] {
            return fail(
                &field,
                format!("times must ascend, got {t} after {}", p.error_times[k - 1]),
            );
        }
        if t >= s.time.end {
            return fail(
                &field,
                format!("must come before time.end = {}, got {t}", s.time.end),
            );
        }
    }
    if !p.error_times.is_empty() && s.reference == Reference::None {
        return fail("probes.error_times", "needs a reference to compare with");
    }
    if !p.error_times.is_empty()
        && matches!(
            s.reference,
            Reference::CylinderArray | Reference::LidDrivenCavity
        )
    {
        return fail(
            "probes.error_times",
            "this reference is a drag coefficient or tabulated points, with no field to compare at given times",
        );
    }
    positive(
        "watchdog.max_density_deviation",
        s.watchdog.max_density_deviation,
    )?;
    positive("watchdog.max_penetration", s.watchdog.max_penetration)?;
    positive("watchdog.max_mach", s.watchdog.max_mach)?;
    if let Some(dt) = s.output.vtk_interval {
        positive("output.vtk_interval", dt)?;
    }
    Ok(())
}

fn fraction(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v > 0.0 && v <= 1.0 {
        Ok(())
    } else {
        fail(field, format!("must lie in (0, 1], got {v}"))
    }
}

fn check_count(field: &str, n: usize) -> Check {
    let need = n as u64 * BYTES_PER_PARTICLE as u64;
    if n > MAX_PARTICLES {
        return fail(
            field,
            format!(
                "{n} particles is more than the {MAX_PARTICLES} a run accepts (it would need about {:.1} GiB)",
                need as f64 / (1u64 << 30) as f64
            ),
        );
    }
    if let Some(avail) = available_memory()
        && need > avail
    {
        return fail(
            field,
            format!(
                "{n} particles need about {:.1} GiB but only {:.1} GiB of memory is available",
                need as f64 / (1u64 << 30) as f64,
                avail as f64 / (1u64 << 30) as f64
            ),
        );
    }
    Ok(())
}

/// Whether a wall confines motion along `axis` (closed shapes confine both).
fn bounds_axis(w: &WallSpec, axis: usize) -> bool {
    match &w.shape {
        ShapeSpec::Plane { normal, .. } => normal[axis].abs() > 1e-12,
        ShapeSpec::Polyline { vertices } => vertices
            .windows(2)
            .any(|s| (s[1][1 - axis] - s[0][1 - axis]).abs() > 1e-12),
        ShapeSpec::Circle { .. } | ShapeSpec::Box { .. } | ShapeSpec::Polygon { .. } => true,
    }
}

fn wall(f: &str, w: &WallSpec) -> Check {
    match &w.shape {
        ShapeSpec::Plane { point: p, normal } => {
            point(&format!("{f}.shape.point"), *p)?;
            point(&format!("{f}.shape.normal"), *normal)?;
            if normal[0] == 0.0 && normal[1] == 0.0 {
                return fail(format!("{f}.shape.normal"), "must not be the zero vector");
            }
        }
        ShapeSpec::Circle { center, radius, .. } => {
            point(&format!("{f}.shape.center"), *center)?;
            positive(&format!("{f}.shape.radius"), *radius)?;
        }
        ShapeSpec::Box { min, max } => rect(&format!("{f}.shape"), *min, *max)?,
        ShapeSpec::Polygon { vertices, .. } => {
            for (k, v) in vertices.iter().enumerate() {
                point(&format!("{f}.shape.vertices[{k}]"), *v)?;
            }
            let verts = vertices.iter().map(|v| glam::DVec2::from(*v)).collect();
            sph_boundary::Polygon::new(verts, true)
                .map_err(|e| FieldError::new(format!("{f}.shape.vertices"), e.to_string()))?;
        }
        ShapeSpec::Polyline { vertices } => {
            for (k, v) in vertices.iter().enumerate() {
                point(&format!("{f}.shape.vertices[{k}]"), *v)?;
            }
            let verts = vertices.iter().map(|v| glam::DVec2::from(*v)).collect();
            sph_boundary::Polyline::new(verts)
                .map_err(|e| FieldError::new(format!("{f}.shape.vertices"), e.to_string()))?;
        }
    }
    match w.contact {
        ContactLaw::Stiffness { k_s, b_s } => {
            positive(&format!("{f}.contact.k_s"), k_s)?;
            non_negative(&format!("{f}.contact.b_s"), b_s)?;
        }
        ContactLaw::Frequency { omega, zeta } => {
            positive(&format!("{f}.contact.omega"), omega)?;
            non_negative(&format!("{f}.contact.zeta"), zeta)?;
        }
        ContactLaw::Acoustic { ratio, zeta } => {
            positive(&format!("{f}.contact.ratio"), ratio)?;
            non_negative(&format!("{f}.contact.zeta"), zeta)?;
        }
    }
    non_negative(&format!("{f}.friction"), w.friction)?;
    if let Some(v) = w.slip_eps {
        positive(&format!("{f}.slip_eps"), v)?;
    }
    if let Some(r) = w.contact_radius {
        non_negative(&format!("{f}.contact_radius"), r)?;
    }
    point(&format!("{f}.velocity"), w.velocity)?;
    if let Some(c) = w.motion.centre {
        point(&format!("{f}.motion.centre"), c)?;
    }
    crate::motion::Motion::of(
        &w.motion,
        w.velocity,
        glam::DVec2::ZERO,
        &format!("{f}.motion"),
    )?;
    Ok(())
}

/// Every wall bounds a part of the domain, and no bounded wall crosses a
/// periodic edge.
fn walls_in_domain(s: &Scene, shapes: &[sph_boundary::Shape]) -> Check {
    use sph_boundary::Surface;
    let d = &s.domain;
    let corners = [
        [d.min[0], d.min[1]],
        [d.max[0], d.min[1]],
        [d.min[0], d.max[1]],
        [d.max[0], d.max[1]],
    ];
    for (k, (w, shape)) in s.walls.iter().zip(shapes).enumerate() {
        let field = format!("walls[{k}].shape");
        // A bounded shape's extent (lower and upper corners of its box).
        let extent = match &w.shape {
            ShapeSpec::Plane { .. } => None,
            ShapeSpec::Circle { center, radius, .. } => Some((
                [center[0] - radius, center[1] - radius],
                [center[0] + radius, center[1] + radius],
            )),
            ShapeSpec::Box { min, max } => Some((*min, *max)),
            ShapeSpec::Polygon { vertices, .. } | ShapeSpec::Polyline { vertices } => {
                let lo = |a: usize| vertices.iter().map(|v| v[a]).fold(f64::INFINITY, f64::min);
                let hi = |a: usize| {
                    vertices
                        .iter()
                        .map(|v| v[a])
                        .fold(f64::NEG_INFINITY, f64::max)
                };
                Some(([lo(0), lo(1)], [hi(0), hi(1)]))
            }
        };
        let outside = match extent {
            None => corners
                .iter()
                .all(|c| shape.project(glam::DVec2::new(c[0], c[1])).distance > 0.0),
            Some((lo, hi)) => {
                hi[0] < d.min[0] || lo[0] > d.max[0] || hi[1] < d.min[1] || lo[1] > d.max[1]
            }
        };
        if outside {
            return fail(
                field,
                "lies outside the domain: it bounds no part of it (move it, or remove it)",
            );
        }
        // A bounded shape acts where it is, not at its periodic copies: the
        // lattice is cut and the contact applied by the shape itself.
        if let Some((lo, hi)) = extent {
            for (a, name) in ["x", "y"].iter().enumerate() {
                if !d.periodic[a] {
                    continue;
                }
                let edge = if lo[a] < d.min[a] {
                    Some(d.min[a])
                } else {
                    (hi[a] > d.max[a]).then_some(d.max[a])
                };
                if let Some(e) = edge {
                    return fail(
                        field,
                        format!(
                            "crosses the periodic edge {name} = {e}: a wall acts only where it is, not at its periodic copy across the edge; move it inside the domain along {name} (or split it into its two parts)"
                        ),
                    );
                }
            }
        }
    }
    Ok(())
}

/// Walls that bound no part of the domain are refused, and so are regions
/// the walls and `subtract` leave empty, `subtract` shapes that cut
/// nothing, obstacles inside the liquid too small to cut it, and regions
/// that share lattice sites.
fn geometry(s: &Scene) -> Check {
    let shapes: Vec<_> = s.walls.iter().map(|w| w.shape.to_shape()).collect();
    walls_in_domain(s, &shapes)?;
    // The lattice at the refined spacing is bounded before it is built.
    let dx = crate::fill::spacing(s);
    lattice_total(s, dx)?;
    let f = crate::fill::sample(s, dx, &shapes);
    for k in 0..s.fluid.len() {
        if f.kept[k] > 0 {
            continue;
        }
        let why = if f.sites[k] == 0 {
            "holds no lattice site (it is smaller than the spacing): enlarge it or use more particles".to_string()
        } else {
            let worst = |v: &[usize]| {
                v.iter()
                    .enumerate()
                    .max_by_key(|(_, n)| **n)
                    .filter(|(_, n)| **n > 0)
                    .map(|(i, _)| i)
            };
            match (worst(&f.removed_by_wall), worst(&f.removed_by_subtract)) {
                (Some(w), _) => format!(
                    "keeps no liquid: all its {} lattice sites lie behind a wall (or, under penalty walls, within half a spacing of one) (walls[{w}] removes the most); move the region or the wall",
                    f.sites[k]
                ),
                (None, Some(q)) => format!(
                    "keeps no liquid: subtract[{q}] removes all its {} lattice sites",
                    f.sites[k]
                ),
                (None, None) => "keeps no liquid".to_string(),
            }
        };
        return fail(format!("fluid[{k}]"), why);
    }
    for (q, n) in f.removed_by_subtract.iter().enumerate() {
        if *n == 0 {
            return fail(
                format!("subtract[{q}]"),
                "removes no liquid: it lies outside every fluid region (or between its lattice sites); move it or remove it",
            );
        }
    }
    // An obstacle inside the liquid must cut it: one that removes nothing is
    // finer than the lattice.
    for (k, w) in s.walls.iter().enumerate() {
        let obstacle = matches!(
            &w.shape,
            ShapeSpec::Circle {
                fluid_inside: false,
                ..
            } | ShapeSpec::Polygon {
                fluid_inside: false,
                ..
            }
        );
        if !obstacle || f.removed_by_wall[k] > 0 {
            continue;
        }
        let probe = match &w.shape {
            ShapeSpec::Circle { center, .. } => *center,
            ShapeSpec::Polygon { vertices, .. } => vertices[0],
            _ => unreachable!("obstacles are circles and polygons"),
        };
        if let Some(i) = s.fluid.iter().position(|r| r.contains(probe)) {
            return fail(
                format!("walls[{k}].shape"),
                format!(
                    "is an obstacle inside fluid[{i}] that removes no lattice site: it is smaller than the spacing {dx:.3e} m; enlarge it or use more particles"
                ),
            );
        }
    }
    // Circles and polygons share the domain's lattice: a site two regions
    // both hold is counted twice.
    let mut start = 0;
    for (j, kept) in f.kept.iter().enumerate() {
        for p in &f.x[start..start + kept] {
            if let Some(i) = s.fluid[..j].iter().position(|r| r.contains([p.x, p.y])) {
                return fail(
                    format!("fluid[{j}]"),
                    format!("overlaps fluid[{i}]: the liquid there would be counted twice"),
                );
            }
        }
        start += kept;
    }
    // The initial fields, at every particle.
    let reference = crate::reference::Analytic::of(s, 1.0)?;
    let init = crate::initial::InitialField::of(s, reference)?;
    init.check(&f.x)?;
    let m = &s.material;
    let floor = m.equation_of_state().pressure_floor();
    for p in &f.x {
        if let Some(q) = init.pressure(*p)
            && q <= floor
        {
            return fail(
                "initial.pressure",
                format!(
                    "{q:.6e} Pa at the particle ({:.6e}, {:.6e}) is at or below the equation of state's floor {floor:.6e} Pa (its pressure as ρ → 0): no density gives it",
                    p.x, p.y,
                ),
            );
        }
    }
    Ok(())
}
