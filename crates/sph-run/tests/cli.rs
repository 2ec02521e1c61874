//! The `sph` binary: bad scenes are refused with their field named, exit
//! code 2 and nothing written; a good run writes every output whole.

use std::path::{Path, PathBuf};
use std::process::Command;

fn sph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sph"))
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sph-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A valid small scene with `edit` applied to its text.
fn scene_text(edit: impl Fn(String) -> String) -> String {
    let base = r#"Scene(
    name: "mini",
    domain: DomainSpec(min: (0.0, 0.0), max: (0.02, 0.01), periodic: (true, false)),
    fluid: [Region(min: (0.0, 0.0), max: (0.02, 0.01))],
    resolution: particles(200),
    kernel: cubic_spline,
    h_over_dx: 1.3,
    walls: [
        WallSpec(shape: plane(point: (0.0, 0.0), normal: (0.0, 1.0)), friction: 0.5),
        WallSpec(shape: plane(point: (0.0, 0.01), normal: (0.0, -1.0)), friction: 0.5),
    ],
    material: Material(background_pressure: 1000.0),
    time: TimeSpec(end: 0.005),
)
"#;
    edit(base.to_string())
}

/// A scene edit: the good scene's text in, a bad one out.
type Edit = Box<dyn Fn(String) -> String>;

/// Each case (what is wrong, edit of the good scene, fragment the error
/// must show) is refused by `sph check` and `sph run` with exit 2 and the
/// fragment, no panic and no output folder.
fn refused(tag: &str, cases: Vec<(&str, Edit, &str)>) {
    let dir = temp(tag);
    for (what, edit, fragment) in cases {
        let file = dir.join("scene.ron");
        std::fs::write(&file, scene_text(edit)).unwrap();
        for sub in ["check", "run"] {
            let out = dir.join(format!("out-{sub}"));
            let mut cmd = sph();
            cmd.arg(sub).arg(&file);
            if sub == "run" {
                cmd.arg("--out").arg(&out).arg("--quiet");
            }
            let o = cmd.output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{what} ({sub}): {err}");
            assert!(
                err.contains(fragment),
                "{what} ({sub}): `{err}` lacks `{fragment}`"
            );
            assert!(!err.contains("panicked"), "{what}: {err}");
            assert!(
                !out.exists(),
                "{what}: a refused scene wrote {}",
                out.display()
            );
        }
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn bad_values_are_refused_with_their_field_named() {
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "syntax",
            Box::new(|s| s.replace("h_over_dx: 1.3,", "h_over_dx: 1.3")),
            "scene.ron:8:5: Expected comma",
        ),
        (
            "negative count",
            Box::new(|s| s.replace("particles(200)", "particles(-5)")),
            "scene.ron:5:",
        ),
        (
            "zero particles",
            Box::new(|s| s.replace("particles(200)", "particles(0)")),
            "field `resolution`",
        ),
        (
            "zero-width channel",
            Box::new(|s| s.replace("max: (0.02, 0.01), periodic", "max: (0.02, 0.0), periodic")),
            "field `domain.max`",
        ),
        (
            "NaN",
            Box::new(|s| s.replace("h_over_dx: 1.3", "h_over_dx: NaN")),
            "field `h_over_dx`: must be a finite number",
        ),
        (
            "fluid outside the domain",
            Box::new(|s| s.replace("max: (0.02, 0.01))]", "max: (0.03, 0.01))]")),
            "field `fluid[0]`",
        ),
        (
            "open axis without a wall",
            Box::new(|s| {
                let start = s.find("walls: [").unwrap();
                let end = s.find("],\n    material").unwrap();
                format!("{}walls: [{}", &s[..start], &s[end..])
            }),
            "field `walls`: the y axis is not periodic",
        ),
        (
            "unknown kernel",
            Box::new(|s| s.replace("kernel: cubic_spline", "kernel: gaussian")),
            "scene.ron:6:",
        ),
        (
            "h/dx out of range",
            Box::new(|s| s.replace("h_over_dx: 1.3", "h_over_dx: 5.0")),
            "field `h_over_dx`: 5 is outside",
        ),
        (
            "too many particles",
            Box::new(|s| s.replace("particles(200)", "particles(4000000000)")),
            "GiB",
        ),
        (
            "unknown field",
            Box::new(|s| s.replace("kernel: cubic_spline", "kernal: cubic_spline")),
            "scene.ron:6:",
        ),
        (
            "negative friction",
            Box::new(|s| s.replacen("friction: 0.5", "friction: -0.5", 1)),
            "field `walls[0].friction`: must not be negative",
        ),
        (
            "domain too short for the kernel",
            Box::new(|s| s.replace("particles(200)", "particles(3)")),
            "field `domain`",
        ),
        (
            "implicit scheme with artificial viscosity",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,\n    viscous_scheme: crank_nicolson,",
                )
            }),
            "field `viscous_scheme`: `crank_nicolson` integrates the laminar viscosity implicitly",
        ),
    ];
    refused("bad-values", cases);
}

#[test]
fn bad_fields_and_ranges_are_refused_with_their_field_named() {
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "Heun with summation density",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,\n    density: summation,\n    integrator: heun,",
                )
            }),
            "field `integrator`: `heun` predicts the continuity density",
        ),
        (
            "unknown wall model",
            Box::new(|s| s.replace("h_over_dx: 1.3,", "h_over_dx: 1.3,\n    wall_model: glass,")),
            "scene.ron:8:",
        ),
        (
            "error times out of order",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,\n    reference: poiseuille,\n    probes: ProbeSpec(error_times: [0.004, 0.002]),",
                )
            }),
            "field `probes.error_times[1]`: times must ascend",
        ),
        (
            "error times without a reference",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,\n    probes: ProbeSpec(error_times: [0.002]),",
                )
            }),
            "field `probes.error_times`: needs a reference",
        ),
        (
            "Poiseuille reference with a third wall",
            Box::new(|s| {
                s.replace(
                    "    ],
    material",
                    "        WallSpec(shape: circle(center: (0.01, 0.005), radius: 0.001, fluid_inside: false)),
    ],
    reference: poiseuille,
    material",
                )
            }),
            "field `walls[2].shape`: reference `poiseuille`: is not a plane",
        ),
        (
            "a Stokes-plate reference with a body force",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,\n    reference: stokes_plate,",
                )
            }),
            "field `body_force`: `stokes_plate` is driven by its wall alone",
        ),
        (
            "a Taylor–Couette reference on plane walls",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,\n    reference: taylor_couette,",
                )
            }),
            "field `walls[0].shape`: `taylor_couette` needs exactly two circle walls",
        ),
        (
            "Poiseuille reference with the force across the channel",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,
    reference: poiseuille,
    body_force: (9.81, 1.0),",
                )
            }),
            "field `body_force`: reference `poiseuille`: the body force must lie along the channel",
        ),
        (
            "Couette reference with no sliding wall",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,
    reference: couette,",
                )
            }),
            "field `walls`: reference `couette` needs the two channel walls to slide",
        ),
        (
            "Couette reference with one wall only",
            Box::new(|s| {
                s.replace(
                    "        WallSpec(shape: plane(point: (0.0, 0.01), normal: (0.0, -1.0)), friction: 0.5),
",
                    "",
                )
                .replace("h_over_dx: 1.3,", "h_over_dx: 1.3,
    reference: couette,")
            }),
            "field `walls`: reference `couette`: a plane channel needs exactly one upper",
        ),
        (
            "scene name that is a path",
            Box::new(|s| s.replace("name: \"mini\"", "name: \"../../escape\"")),
            "field `name`: must be a plain file name",
        ),
        (
            "overlapping fluid regions",
            Box::new(|s| {
                s.replace(
                    "fluid: [Region(min: (0.0, 0.0), max: (0.02, 0.01))]",
                    "fluid: [Region(min: (0.0, 0.0), max: (0.02, 0.01)), Region(min: (0.01, 0.0), max: (0.015, 0.005))]",
                )
            }),
            "field `fluid[1]`: overlaps fluid[0]",
        ),
        (
            "fluid all behind a wall",
            Box::new(|s| s.replace("point: (0.0, 0.0), normal", "point: (0.0, 0.0101), normal")),
            "field `fluid[0]`: keeps no liquid: all its 200 lattice sites lie behind a wall",
        ),
        (
            "a subtract shape that cuts nothing",
            Box::new(|s| {
                s.replace(
                    "    resolution:",
                    "    subtract: [circle(center: (0.01, 0.005), radius: 1e-6)],\n    resolution:",
                )
            }),
            "field `subtract[0]`: removes no liquid",
        ),
    ];
    refused("bad-ranges", cases);
}

#[test]
fn bad_combinations_are_refused_with_their_field_named() {
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "an obstacle finer than the lattice",
            Box::new(|s| {
                s.replace(
                    "    ],\n    material",
                    "        WallSpec(shape: circle(center: (0.01, 0.005), radius: 1e-6, fluid_inside: false)),\n    ],\n    material",
                )
            }),
            "field `walls[2].shape`: is an obstacle inside fluid[0] that removes no lattice site",
        ),
        (
            "an initial field with an unknown name",
            Box::new(|s| {
                s.replace(
                    "    resolution:",
                    "    initial: InitialSpec(velocity: expression(u: \"U*y\", v: \"0\")),\n    resolution:",
                )
            }),
            "field `initial.velocity.u`: \"U*y\" uses the unknown name `U`",
        ),
        (
            "an initial field that is not finite",
            Box::new(|s| {
                s.replace(
                    "    resolution:",
                    "    initial: InitialSpec(constants: {\"a\": 0.004}, velocity: expression(u: \"1/(y-a)^0.5\", v: \"0\")),\n    resolution:",
                )
            }),
            "field `initial.velocity`: is not finite at the particle",
        ),
        (
            "an initial pressure under summation density",
            Box::new(|s| {
                s.replace(
                    "    resolution:",
                    "    density: summation,\n    initial: InitialSpec(pressure: Some(\"0\")),\n    resolution:",
                )
            }),
            "field `initial.pressure`: needs `density: continuity`",
        ),
        (
            "a wall motion ramp of no duration",
            Box::new(|s| {
                s.replace(
                    "    ],\n    material",
                    "        WallSpec(shape: circle(center: (0.01, 0.005), radius: 0.002, fluid_inside: false), motion: (angular_velocity: ramp(to: 1.0, time: 0.0))),\n    ],\n    material",
                )
            }),
            "field `walls[2].motion.angular_velocity.time`: must be a positive duration",
        ),
        (
            "a wall motion formula with an unknown name",
            Box::new(|s| {
                s.replace(
                    "    ],\n    material",
                    "        WallSpec(shape: circle(center: (0.01, 0.005), radius: 0.002, fluid_inside: false), motion: (velocity: (expression(\"U * t\"), constant(0.0)))),\n    ],\n    material",
                )
            }),
            "field `walls[2].motion.velocity[0]`: \"U * t\" uses the unknown name `U`",
        ),
        (
            "wall outside the domain",
            Box::new(|s| {
                s.replace(
                    "    ],\n    material",
                    "        WallSpec(shape: circle(center: (0.5, 0.5), radius: 0.01, fluid_inside: false)),\n    ],\n    material",
                )
            }),
            "field `walls[2].shape`: lies outside the domain",
        ),
    ];
    refused("bad-combinations", cases);
}

#[test]
fn bad_references_are_refused_with_their_field_named() {
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "an obstacle across a periodic edge",
            Box::new(|s| {
                s.replace(
                    "    ],\n    material",
                    "        WallSpec(shape: circle(center: (0.0, 0.005), radius: 0.002, fluid_inside: false)),\n    ],\n    material",
                )
            }),
            "field `walls[2].shape`: crosses the periodic edge x = 0",
        ),
        (
            "a tiny region's lattice far larger than asked",
            Box::new(|s| {
                s.replace(
                    "fluid: [Region(min: (0.0, 0.0), max: (0.02, 0.01))]",
                    "fluid: [Region(min: (0.0, 0.0), max: (1e-18, 0.01))]",
                )
                .replace("particles(200)", "particles(1)")
            }),
            "field `fluid`: the regions' lattices hold 100000000 particles",
        ),
        (
            "too many profile bins",
            Box::new(|s| {
                s.replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,\n    probes: ProbeSpec(bins: Some(4000000000)),",
                )
            }),
            "field `probes.bins`: 4000000000 bins is more than",
        ),
        (
            "a sound speed whose pressure overflows",
            Box::new(|s| {
                s.replace(
                    "background_pressure: 1000.0",
                    "background_pressure: 1000.0, sound_speed: 1e200",
                )
            }),
            "the scene cannot start",
        ),
        (
            "zero-width channel between the walls",
            Box::new(|s| s.replace("point: (0.0, 0.01), normal", "point: (0.0, 0.0), normal")),
            "field `fluid[0]`: keeps no liquid",
        ),
        (
            "a domain whose wall-particle search would not end",
            Box::new(|s| {
                s.replace(
                    "domain: DomainSpec(min: (0.0, 0.0), max: (0.02, 0.01), periodic: (true, false))",
                    "domain: DomainSpec(min: (-1e4, 0.0), max: (1e4, 0.01), periodic: (true, false))",
                )
                .replace("    time: TimeSpec", "    wall_model: dummy,\n    time: TimeSpec")
            }),
            "field `domain`: the wall particles are sought among the domain's lattice sites",
        ),
        (
            "a domain whose width overflows",
            Box::new(|s| {
                s.replace(
                    "domain: DomainSpec(min: (0.0, 0.0), max: (0.02, 0.01)",
                    "domain: DomainSpec(min: (-1e308, 0.0), max: (1e308, 0.01)",
                )
            }),
            "field `domain`: its extent overflows to infinity",
        ),
        (
            "hydrostatic reference without a floor",
            Box::new(|s| {
                s.replace(
                    "        WallSpec(shape: plane(point: (0.0, 0.0), normal: (0.0, 1.0)), friction: 0.5),
",
                    "",
                )
                .replace(
                    "h_over_dx: 1.3,",
                    "h_over_dx: 1.3,
    reference: hydrostatic,
    body_force: (0.0, -9.81),",
                )
            }),
            "field `reference`: `hydrostatic` needs a floor",
        ),
    ];
    refused("bad-references", cases);
}

#[test]
fn a_bad_override_names_its_key_and_a_missing_file_is_named() {
    let dir = temp("bad-override");
    // A bad override names its key; a missing file is named.
    let file = dir.join("scene.ron");
    std::fs::write(&file, scene_text(|s| s)).unwrap();
    let o = sph()
        .args(["check"])
        .arg(&file)
        .args(["--set", "time.ned=1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("field `time.ned`"));
    let o = sph().args(["check", "no/such/scene.ron"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no/such/scene.ron"));
    let _ = std::fs::remove_dir_all(dir);
}

fn header(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap_or("")
        .to_string()
}

#[test]
fn a_run_writes_every_output_whole() {
    let dir = temp("good");
    let file = dir.join("scene.ron");
    std::fs::write(
        &file,
        scene_text(|s| {
            s.replace(
                "time: TimeSpec(end: 0.005)",
                "time: TimeSpec(end: 0.005),\n    output: OutputSpec(vtk_interval: Some(0.0025))",
            )
        }),
    )
    .unwrap();
    let out = dir.join("out");
    let o = sph()
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(header(&out.join("profile.csv")), "y,u_mean,count");
    assert_eq!(header(&out.join("pressure.csv")), "y,p_mean,count");
    assert_eq!(
        header(&out.join("timeseries.csv")),
        "t,u_centre,kinetic_energy,max_density_deviation"
    );
    assert_eq!(header(&out.join("particles.csv")), "id,x,y,vx,vy,rho,p,m");
    let summary = sph_run::Summary::read(&out).unwrap();
    assert_eq!(summary.status, sph_run::Status::Completed);
    let n = summary.derived.particles as u64;
    let rows = std::fs::read_to_string(out.join("particles.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows as u64, n + 1);
    let p = &summary.phases;
    for (key, t) in [
        ("neighbors", p.neighbors),
        ("density", p.density),
        ("forces", p.forces),
        ("contact", p.contact),
        ("wall_loads", p.wall_loads),
        ("integration", p.integration),
        ("shifting", p.shifting),
        ("probes", p.probes),
    ] {
        assert!(t >= 0.0, "{key}");
    }
    assert!(summary.scene.timestep.cfl > 0.0);
    for svg in ["profile.svg", "settling.svg", "particles.svg"] {
        let text = std::fs::read_to_string(out.join(svg)).unwrap();
        assert!(
            text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
            "{svg}"
        );
    }
    // The profile figure has its velocity and its pressure panel; the
    // particle picture one dot per particle of particles.csv.
    let profile = std::fs::read_to_string(out.join("profile.svg")).unwrap();
    assert!(profile.contains("mean axial velocity") && profile.contains("mean pressure"));
    let dots = std::fs::read_to_string(out.join("particles.svg"))
        .unwrap()
        .matches("<circle")
        .count();
    let rows = std::fs::read_to_string(out.join("particles.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(dots, rows);
    // VTK: frames at 0, 0.0025 and 0.005 s, and the collection naming them,
    // each frame read back; the last one holds the state of particles.csv.
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3, "{pvd}");
    let mut times = Vec::new();
    for entry in pvd.split("<DataSet").skip(1) {
        let t: f64 = attr(entry, "timestep").parse().unwrap();
        let file = attr(entry, "file");
        let arrays = read_vtu(&out.join(file));
        let n = arrays["Points"].len() / 3;
        assert!(n > 0, "{file}");
        assert_eq!(arrays["velocity"].len(), 3 * n, "{file}");
        for name in ["density", "pressure", "mass"] {
            assert_eq!(arrays[name].len(), n, "{file}: {name}");
        }
        times.push((t, arrays));
    }
    assert!(times.windows(2).all(|w| w[0].0 < w[1].0));
    assert!((times[2].0 - 0.005).abs() < 1e-12);
    let last = &times[2].1;
    let csv = std::fs::read_to_string(out.join("particles.csv")).unwrap();
    for (i, line) in csv.lines().skip(1).enumerate() {
        let c: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        // id,x,y,vx,vy,rho,p,m against the frame's arrays, in storage
        // order (the CSV's `{:e}` prints each value to round-trip).
        let expect = [
            (c[1], last["Points"][3 * i]),
            (c[2], last["Points"][3 * i + 1]),
            (c[3], last["velocity"][3 * i]),
            (c[4], last["velocity"][3 * i + 1]),
            (c[5], last["density"][i]),
            (c[6], last["pressure"][i]),
            (c[7], last["mass"][i]),
        ];
        for (k, (a, b)) in expect.into_iter().enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "particle {i}, column {k}");
        }
    }
    // No temporary files are left behind.
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp-"), "left {name}");
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn unwritable_output_folder_is_refused_before_the_run() {
    let dir = temp("ro");
    let blocker = dir.join("file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let o = sph()
        .args(["run", "tube", "--quiet", "--out"])
        .arg(blocker.join("sub"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("file/sub"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn cases_and_check_describe_the_run() {
    let o = sph().arg("cases").output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("tube") && text.contains("poiseuille"));
    let o = sph().args(["check", "poiseuille"]).output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("Viscous binds"), "{text}");
    assert!(text.contains("peak 1.2500e-5 m/s"), "{text}");
    let o = sph()
        .args(["check", "--particles", "3000", "tube"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("particles    3003") || text.contains("particles    30"),
        "{text}"
    );
}

#[test]
fn a_calibration_table_sets_the_value_of_its_count() {
    let dir = temp("calibration");
    let table = r#"{"version": 1, "scene": "tube", "params": ["viscosity.alpha"],
        "reference_particles": 3000, "matching": "profile",
        "entries": [{"particles": 300, "values": [0.0421], "mismatch": 0.01}]}"#;
    std::fs::write(dir.join("calibration.json"), table).unwrap();
    let d = dir.to_str().unwrap();
    let o = sph()
        .args(["check", "tube", "--particles", "300", "--calibration", d])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("alpha = 0.0421"), "{text}");
    // `--set` wins over the table.
    let o = sph()
        .args(["check", "tube", "--particles", "300", "--calibration", d])
        .args(["--set", "viscosity.alpha=0.05"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&o.stdout).contains("alpha = 0.0500"));
    // A count the table does not hold, another scene, or no table: exit 2,
    // the file named.
    for args in [
        vec!["check", "tube", "--particles", "600"],
        vec!["check", "poiseuille", "--particles", "300"],
    ] {
        let o = sph()
            .args(&args)
            .args(["--calibration", d])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("calibration.json"), "{err}");
    }
    let o = sph()
        .args([
            "check",
            "tube",
            "--calibration",
            dir.join("none").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scenes_are_read_from_regular_files_only() {
    for special in ["/dev/zero", "/dev/null"] {
        if !Path::new(special).exists() {
            continue;
        }
        let o = sph().args(["check", special]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{special}: {err}");
        assert!(err.contains("not a regular file"), "{special}: {err}");
    }
}

#[test]
fn a_failure_names_the_particle_its_position_and_the_limits() {
    let dir = temp("diagnosis");
    // A Tait exponent whose pressure overflows at the first compression,
    // and a body force no step can follow.
    for (what, set) in [
        ("overflow", "material.gamma=1e300"),
        ("collapsed step", "body_force=(1e300, 0.0)"),
    ] {
        let out = dir.join(what.replace(' ', "-"));
        let o = sph()
            .args([
                "run",
                "tube",
                "--quiet",
                "--set",
                "time.end=0.01",
                "--set",
                set,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(matches!(o.status.code(), Some(2 | 3)), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
        if o.status.code() == Some(3) {
            assert!(
                err.contains("at particle") && err.contains("time-step limits then"),
                "{what}: {err}"
            );
            let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
            assert!(summary.contains("\"diagnosis\": {"), "{what}");
        } else {
            assert!(!out.exists(), "{what}: a refused scene wrote its folder");
        }
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// The value of `name="..."` in an XML tag's text.
fn attr<'a>(tag: &'a str, name: &str) -> &'a str {
    let key = format!("{name}=\"");
    let start = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    let len = tag[start..].find('"').unwrap();
    &tag[start..start + len]
}

/// Reads a `.vtu` with raw appended data (UInt64 block headers, little
/// endian) into its arrays by name, as `f64`, independently of the writer:
/// the header's tags give each array's type and offset after the `_` that
/// opens the appended block.
fn read_vtu(path: &Path) -> std::collections::HashMap<String, Vec<f64>> {
    let bytes = std::fs::read(path).unwrap();
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .expect("appended data");
    let head = std::str::from_utf8(&bytes[..at]).unwrap();
    assert!(
        head.contains("byte_order=\"LittleEndian\"") && head.contains("header_type=\"UInt64\"")
    );
    let base = at + bytes[at..].iter().position(|&b| b == b'_').unwrap() + 1;
    let mut out = std::collections::HashMap::new();
    for tag in head.split("<DataArray").skip(1) {
        let tag = &tag[..tag.find("/>").unwrap()];
        let (name, ty) = (attr(tag, "Name"), attr(tag, "type"));
        let offset: usize = attr(tag, "offset").parse().unwrap();
        let start = base + offset;
        let len = u64::from_le_bytes(bytes[start..start + 8].try_into().unwrap()) as usize;
        let data = &bytes[start + 8..start + 8 + len];
        let values: Vec<f64> = match ty {
            "Float64" => data
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect(),
            "Int64" => data
                .chunks_exact(8)
                .map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64)
                .collect(),
            "UInt8" => data.iter().map(|&b| b as f64).collect(),
            other => panic!("unexpected type {other}"),
        };
        out.insert(name.to_string(), values);
    }
    let n = out["Points"].len() / 3;
    assert_eq!(
        out["connectivity"],
        (0..n).map(|i| i as f64).collect::<Vec<_>>()
    );
    assert_eq!(out["types"], vec![1.0; n]);
    out
}

#[test]
fn check_prints_what_the_walls_cut_from_the_regions() {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/tube_cylinder.ron");
    let o = sph().arg("check").arg(&case).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    let line = text
        .lines()
        .find(|l| l.contains("lattice sites in the regions"))
        .unwrap_or_else(|| panic!("no cut line in {text}"));
    // The cylinder (walls[2], radius 2 mm) removes the sites inside it and
    // within half a spacing: about π (r + dx/2)² / dx² of them.
    let removed: usize = line
        .split("walls[2] ")
        .nth(1)
        .and_then(|s| s.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no walls[2] count in {line}"));
    let particles: usize = text
        .lines()
        .find_map(|l| l.strip_prefix("particles"))
        .and_then(|s| s.trim().parse().ok())
        .unwrap();
    let dx = (0.02 * 0.01 / (particles + removed) as f64).sqrt();
    let hole = std::f64::consts::PI * (0.002 + 0.5 * dx).powi(2) / (dx * dx);
    assert!(
        (removed as f64 - hole).abs() < 0.1 * hole,
        "{removed} removed, about {hole:.0} expected"
    );
}

#[test]
fn a_reader_that_goes_away_is_no_panic() {
    // `sph check … | head -1`: the reader closes the pipe before the
    // command has written; the command still ends well and says nothing
    // of it.
    for args in [&["cases"][..], &["check", "cavity"]] {
        let mut child = sph()
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// Standard output and standard error on a full disk (`/dev/full`: every
/// write fails with ENOSPC): no panic, and the exit code the run earned —
/// 2 for a bad scene, 3 for a failed simulation, 0 for a completed run
/// whose closing lines alone were lost (its files, `summary.json` last,
/// are whole and say everything those lines say).
#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_under_stdout_and_stderr_costs_the_messages_only() {
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    let code = |args: &[&str], out: Option<&Path>| {
        let mut c = sph();
        c.args(args);
        if let Some(out) = out {
            c.arg("--out").arg(out).args(["--threads", "1"]);
        }
        c.stdout(full()).stderr(full()).status().unwrap().code()
    };
    let d = temp("devfull");
    let bad = d.join("bad.ron");
    std::fs::write(
        &bad,
        scene_text(|s| s.replace("h_over_dx: 1.3", "h_over_dx: -1.0")),
    )
    .unwrap();
    let bad = bad.to_str().unwrap();
    assert_eq!(code(&["check", bad], None), Some(2));
    assert_eq!(code(&["run", bad], Some(&d.join("bad"))), Some(2));
    assert_eq!(code(&["check", "poiseuille"], None), Some(0));
    assert_eq!(code(&["cases"], None), Some(0));
    let failed = [
        "run",
        "tube",
        "--set",
        "time.end=0.05",
        "--set",
        "watchdog.max_density_deviation=1e-12",
    ];
    assert_eq!(code(&failed, Some(&d.join("failed"))), Some(3));
    let ok = ["run", "tube", "--set", "time.end=0.005"];
    assert_eq!(code(&ok, Some(&d.join("ok"))), Some(0));
    assert!(d.join("ok").join("summary.json").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

/// A cavity at a Reynolds number Ghia et al. did not tabulate (250) is
/// compared with the converged solution the run solves itself, which is
/// cached: `sph check` names the cache file it will go to, the first run
/// writes it, and a second run reads it back (the file untouched) and
/// reports the same comparison.
#[test]
fn a_cavity_at_any_steady_reynolds_number_solves_its_reference_once() {
    let dir = temp("cavity-re");
    let cache = dir.join("cache");
    let args = |out: &Path| {
        let mut c = sph();
        c.env("SPH_CACHE_DIR", &cache)
            .args(["run", "cavity", "--particles", "100", "--quiet"])
            .args(["--set", "viscosity.laminar.nu=0.004"])
            .args(["--set", "time.end=0.5", "--set", "output.plots=false"])
            .arg("--out")
            .arg(out);
        c
    };
    let check = || {
        let o = sph()
            .env("SPH_CACHE_DIR", &cache)
            .args(["check", "cavity", "--set", "viscosity.laminar.nu=0.004"])
            .output()
            .unwrap();
        assert!(o.status.success());
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let text = check();
    assert!(
        text.contains("solved at Re = 250 when the run starts")
            && text.contains("Ghia et al.'s tables: none at this Re"),
        "{text}"
    );
    let file = cache.join("cavity-re2.50000e2.json");
    let mut cavities = Vec::new();
    for k in 0..2 {
        let out = dir.join(format!("out{k}"));
        let o = args(&out).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let modified = std::fs::metadata(&file).unwrap().modified().unwrap();
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let c = s["cavity"].clone();
        assert_eq!(c["reynolds"].as_f64(), Some(250.0), "{c}");
        assert!(c["ghia_reynolds"].is_null() && c["rms"].is_null(), "{c}");
        assert!(c["rms_converged"].as_f64().unwrap().is_finite(), "{c}");
        // No Ghia column; the converged one at the 30 points and walls.
        let csv = std::fs::read_to_string(out.join("cavity.csv")).unwrap();
        let rows: Vec<Vec<&str>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        assert!(rows.iter().all(|r| r[3].is_empty()));
        assert_eq!(rows.iter().filter(|r| !r[4].is_empty()).count(), 34);
        cavities.push((c, modified));
    }
    assert_eq!(cavities[0], cavities[1]);
    let text = check();
    assert!(text.contains("converged centrelines cached in"), "{text}");
    // The cached solution is the converged cavity at Re = 250: a clockwise
    // vortex between those at Re = 100 and 400 (the least u along x = L/2).
    let e: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let u_min = e["solution"]["extrema"][0].as_f64().unwrap();
    assert!(u_min < -0.21 && u_min > -0.33, "u_min at Re = 250: {u_min}");
    let orders: Vec<f64> = e["orders"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((orders[15] - 2.0).abs() < 0.1, "observed orders {orders:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
