//! Range and consistency checks of a scene; each failure names its field.

use crate::scene::*;

type Check = Result<(), (String, String)>;

fn fail(field: impl Into<String>, message: impl Into<String>) -> Check {
    Err((field.into(), message.into()))
}

fn finite(field: &str, v: f64) -> Check {
    if v.is_finite() {
        Ok(())
    } else {
        fail(field, format!("must be a finite number, got {v}"))
    }
}

fn positive(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        fail(field, format!("must be positive, got {v}"))
    }
}

fn non_negative(field: &str, v: f64) -> Check {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        fail(field, format!("must not be negative, got {v}"))
    }
}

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

/// Each region's lattice `(nx, ny)` as `Simulation` fills it (every region
/// gets at least one row and one column), in `u128` so that no count
/// overflows before it is bounded.
pub fn lattice_counts(s: &Scene) -> Vec<(u128, u128)> {
    let area: f64 = s
        .fluid
        .iter()
        .map(|r| (r.max[0] - r.min[0]) * (r.max[1] - r.min[1]))
        .sum();
    let target = match s.resolution {
        Resolution::Particles(n) => (area / n as f64).sqrt(),
        Resolution::Spacing(dx) => dx,
    };
    let count = |len: f64| -> u128 {
        let c = (len / target).round();
        if c.is_finite() && c < 1e30 {
            (c as u128).max(1)
        } else {
            u128::MAX / 4
        }
    };
    s.fluid
        .iter()
        .map(|r| (count(r.max[0] - r.min[0]), count(r.max[1] - r.min[1])))
        .collect()
}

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

/// Validates a whole scene.
pub fn validate(s: &Scene) -> Check {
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
        let f = format!("fluid[{i}]");
        rect(&f, r.min, r.max)?;
        for axis in 0..2 {
            if r.min[axis] < d.min[axis] - tol || r.max[axis] > d.max[axis] + tol {
                return fail(
                    f,
                    format!(
                        "region [{:?}, {:?}] extends outside the domain [{:?}, {:?}]",
                        r.min, r.max, d.min, d.max
                    ),
                );
            }
        }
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
            let area: f64 = s
                .fluid
                .iter()
                .map(|r| (r.max[0] - r.min[0]) * (r.max[1] - r.min[1]))
                .sum();
            let n = area / (dx * dx);
            if n > MAX_PARTICLES as f64 {
                check_count("resolution", MAX_PARTICLES + 1)?;
            }
            check_count("resolution", n.round() as usize)?;
        }
    }
    // The lattice as it will be built: every region gets at least a row
    // and a column, so tiny or many regions can hold more than asked.
    let total = lattice_counts(s)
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
    check_count("fluid", total as usize)?;
    for (j, b) in s.fluid.iter().enumerate() {
        for (i, a) in s.fluid[..j].iter().enumerate() {
            let w = a.max[0].min(b.max[0]) - a.min[0].max(b.min[0]);
            let h = a.max[1].min(b.max[1]) - a.min[1].max(b.min[1]);
            if w > tol && h > tol {
                return fail(
                    format!("fluid[{j}]"),
                    format!("overlaps fluid[{i}]: the liquid there would be counted twice"),
                );
            }
        }
    }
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
    match s.viscosity {
        ViscositySpec::Artificial { alpha, beta } => {
            non_negative("viscosity.alpha", alpha)?;
            non_negative("viscosity.beta", beta)?;
        }
        ViscositySpec::ArtificialForNu { nu, beta } => {
            positive("viscosity.nu", nu)?;
            non_negative("viscosity.beta", beta)?;
        }
        ViscositySpec::Laminar { nu } => positive("viscosity.nu", nu)?,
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
    let area: f64 = s
        .fluid
        .iter()
        .map(|r| (r.max[0] - r.min[0]) * (r.max[1] - r.min[1]))
        .sum();
    let dx = match s.resolution {
        Resolution::Particles(n) => (area / n as f64).sqrt(),
        Resolution::Spacing(dx) => dx,
    };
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
    for (i, w) in s.walls.iter().enumerate() {
        wall(&format!("walls[{i}]"), w)?;
    }
    for (axis, name) in ["x", "y"].iter().enumerate() {
        if !d.periodic[axis] && !s.walls.iter().any(|w| bounds_axis(w, axis)) {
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
    if s.viscous_scheme != ViscousScheme::Explicit
        && !matches!(s.viscosity, ViscositySpec::Laminar { .. })
    {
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
    positive(
        "watchdog.max_density_deviation",
        s.watchdog.max_density_deviation,
    )?;
    positive("watchdog.max_penetration", s.watchdog.max_penetration)?;
    positive("watchdog.max_mach", s.watchdog.max_mach)?;
    if let Some(dt) = s.output.vtk_interval {
        positive("output.vtk_interval", dt)?;
    }
    // The reference must fit the scene's own walls and force.
    crate::reference::Analytic::of(s, 1.0)?;
    geometry(s)?;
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
                .map_err(|e| (format!("{f}.shape.vertices"), e.to_string()))?;
        }
        ShapeSpec::Polyline { vertices } => {
            for (k, v) in vertices.iter().enumerate() {
                point(&format!("{f}.shape.vertices[{k}]"), *v)?;
            }
            let verts = vertices.iter().map(|v| glam::DVec2::from(*v)).collect();
            sph_boundary::Polyline::new(verts)
                .map_err(|e| (format!("{f}.shape.vertices"), e.to_string()))?;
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
    point(&format!("{f}.velocity"), w.velocity)
}

/// Walls that bound no part of the domain, and liquid that starts behind a
/// wall, are refused.
fn geometry(s: &Scene) -> Check {
    use sph_boundary::Surface;
    let d = &s.domain;
    let corners = [
        [d.min[0], d.min[1]],
        [d.max[0], d.min[1]],
        [d.min[0], d.max[1]],
        [d.max[0], d.max[1]],
    ];
    let shapes: Vec<_> = s
        .walls
        .iter()
        .map(|w| crate::sim::shape(&w.shape))
        .collect();
    for (k, (w, shape)) in s.walls.iter().zip(&shapes).enumerate() {
        let field = format!("walls[{k}].shape");
        let outside = match &w.shape {
            ShapeSpec::Plane { .. } => corners
                .iter()
                .all(|c| shape.project(glam::DVec2::new(c[0], c[1])).distance > 0.0),
            ShapeSpec::Circle { center, radius, .. } => {
                center[0] + radius < d.min[0]
                    || center[0] - radius > d.max[0]
                    || center[1] + radius < d.min[1]
                    || center[1] - radius > d.max[1]
            }
            ShapeSpec::Box { min, max } => {
                max[0] < d.min[0] || min[0] > d.max[0] || max[1] < d.min[1] || min[1] > d.max[1]
            }
            ShapeSpec::Polygon { vertices, .. } | ShapeSpec::Polyline { vertices } => {
                let lo = |a: usize| vertices.iter().map(|v| v[a]).fold(f64::INFINITY, f64::min);
                let hi = |a: usize| {
                    vertices
                        .iter()
                        .map(|v| v[a])
                        .fold(f64::NEG_INFINITY, f64::max)
                };
                hi(0) < d.min[0] || lo(0) > d.max[0] || hi(1) < d.min[1] || lo(1) > d.max[1]
            }
        };
        if outside {
            return fail(
                field,
                "lies outside the domain: it bounds no part of it (move it, or remove it)",
            );
        }
    }
    if shapes.is_empty() {
        return Ok(());
    }
    let (x, _, _, _) = crate::sim::lattice(s);
    let counts = lattice_counts(s);
    let mut region = 0;
    let mut end = (counts[0].0 * counts[0].1) as usize;
    for (i, p) in x.iter().enumerate() {
        while i >= end && region + 1 < counts.len() {
            region += 1;
            end += (counts[region].0 * counts[region].1) as usize;
        }
        for (k, shape) in shapes.iter().enumerate() {
            if shape.project(*p).distance < 0.0 {
                return fail(
                    format!("fluid[{region}]"),
                    format!(
                        "starts with liquid behind walls[{k}] (the lattice site ({:.6e}, {:.6e}) is on the wall's far side): move the region or the wall",
                        p.x, p.y
                    ),
                );
            }
        }
    }
    Ok(())
}
