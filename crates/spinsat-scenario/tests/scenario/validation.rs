//! Fixture validation: the embedded paper fixture reproduces paper Table 1 and the
//! closed-form mass properties, and every kind of bad input is rejected with a message
//! that names the field path and the offending value — never a panic.

use approx::assert_relative_eq;
use spinsat_scenario::{ModelKind, Override, PAPER_FIXTURE_TOML, Pose, Scenario, ScenarioError};

#[test]
fn closed_form_paper_fixture_mass_properties() {
    let s = Scenario::paper();
    // Paper Table 1: a solid cylinder of 150 kg, r = 0.6 m, h = 1.7 m.
    let j0 = s.satellite.inertia_kg_m2;
    assert_relative_eq!(j0[(0, 0)], 27.0, epsilon = 1e-12);
    assert_relative_eq!(j0[(1, 1)], 49.625, epsilon = 1e-12);
    assert_relative_eq!(j0[(2, 2)], 49.625, epsilon = 1e-12);
    // I_h = m (w² + t²)/12 + m d² = 2 (0.25 + 0.0025)/12 + 2·0.0625 (docs/physics.md §2).
    assert_relative_eq!(s.unfold_hinge_inertia_kg_m2(), 0.1670833, epsilon = 1e-7);
    assert_eq!(s.cases.len(), 6);
    let names: Vec<_> = s.cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "unfold-te0.01",
            "unfold-te0.4",
            "expand-te0.01",
            "expand-te0.08",
            "unfold-stuck3",
            "expand-late2"
        ]
    );
    assert_eq!(s.case("expand-te0.08").unwrap().model, ModelKind::Expand);
    // The stowed U pack lies with its lever along t_k: CoM at 0.6 e_k + 0.25 t_k.
    let c = s.unfold_pack_com_m(1, s.unfold.stowed_angle_rad);
    let expect = s.ips.radial(1) * 0.6 + s.ips.tangential(1) * 0.25;
    assert_relative_eq!(c, expect, epsilon = 1e-15);
}

#[test]
fn closed_form_spin_axis_ratios_of_spec() {
    // docs/physics.md §2: J_x / J_transverse ≈ 0.54 bare, 0.58 stowed, 0.60 U deployed, 0.61 E
    // deployed. Deployed U by hand: J_x = 27 + 3 (0.0420833 + 2·0.85²) = 31.4613,
    // J_t = 49.625 + 2·0.85²·1.5 + 1.5 (0.1070833 + 0.1483333) = 52.1756.
    let s = Scenario::paper();
    let ratio = |m, p| {
        let (_, c, j) = s.composite(m, p);
        assert!(
            c.norm() < 1e-12,
            "three evenly spaced IPS keep the CoM on the axis"
        );
        j[(0, 0)] / j[(1, 1)].max(j[(2, 2)])
    };
    let (_, _, ju) = s.composite(ModelKind::Unfold, Pose::Deployed);
    assert_relative_eq!(ju[(0, 0)], 31.46125, epsilon = 1e-5);
    assert_relative_eq!(ju[(1, 1)], 52.17562, epsilon = 1e-5);
    assert_relative_eq!(ju[(1, 1)], ju[(2, 2)], epsilon = 1e-12);
    assert!((ratio(ModelKind::Unfold, Pose::Stowed) - 0.58).abs() < 0.01);
    assert!((ratio(ModelKind::Unfold, Pose::Deployed) - 0.60).abs() < 0.01);
    assert!((ratio(ModelKind::Expand, Pose::Deployed) - 0.61).abs() < 0.01);
}

/// One bad fixture per kind: (what is wrong, text to replace, replacement, the field path
/// or phrase the message must contain, the offending value it must show).
const BAD: &[(&str, &str, &str, &str, &str)] = &[
    (
        "syntax error",
        "mass_kg = 150.0",
        "mass_kg = = 150.0",
        "TOML syntax error",
        ":7:",
    ),
    (
        "unknown key",
        "radius_m = 0.6\n",
        "radius_m = 0.6\nradius_mm = 600\n",
        "radius_mm",
        "unknown field",
    ),
    (
        "wrong type",
        "mass_kg = 150.0",
        "mass_kg = \"heavy\"",
        "satellite.mass_kg",
        "heavy",
    ),
    (
        "missing field",
        "height_m = 1.7\n",
        "",
        "satellite",
        "height_m",
    ),
    (
        "NaN",
        "mass_kg = 150.0",
        "mass_kg = nan",
        "satellite.mass_kg",
        "NaN",
    ),
    (
        "infinity",
        "omega0_rad_s = [10.0, 0.03, 0.03]",
        "omega0_rad_s = [10.0, inf, 0.03]",
        "satellite.omega0_rad_s[1]",
        "inf",
    ),
    (
        "non-positive mass",
        "mass_kg = 2.0",
        "mass_kg = 0.0",
        "ips.mass_kg",
        "got 0",
    ),
    (
        "non-positive length",
        "sphere_radius_m = 0.3",
        "sphere_radius_m = -0.3",
        "expand.sphere_radius_m",
        "-0.3",
    ),
    (
        "non-positive step",
        "output_step_s = 1.0e-3\n\n[[case]]\nname = \"unfold-te0.4\"",
        "output_step_s = 0.0\n\n[[case]]\nname = \"unfold-te0.4\"",
        "case[0].output_step_s",
        "got 0",
    ),
    (
        "negative stiffness",
        "stiffness_per_s2 = 100.0",
        "stiffness_per_s2 = -100.0",
        "unfold.stiffness_per_s2",
        "-100",
    ),
    (
        "negative damping",
        "damping_n_s_per_m = 2.828e4",
        "damping_n_s_per_m = -2.828e4",
        "expand.stop.damping_n_s_per_m",
        "-28280",
    ),
    (
        "negative interval",
        "interval_s = 0.08",
        "interval_s = -0.08",
        "case[3].interval_s",
        "-0.08",
    ),
    (
        "end before last release",
        "interval_s = 0.4\nend_s = 2.0",
        "interval_s = 0.4\nend_s = 0.7",
        "case[1].end_s",
        "0.8",
    ),
    (
        "inertia not positive definite",
        "height_m = 1.7\n",
        "height_m = 1.7\ninertia_kg_m2 = [[27.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 49.6]]\n",
        "satellite.inertia_kg_m2",
        "-1",
    ),
    (
        "inertia breaks triangle inequality",
        "height_m = 1.7\n",
        "height_m = 1.7\ninertia_kg_m2 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]]\n",
        "satellite.inertia_kg_m2",
        "triangle",
    ),
    (
        "unknown model",
        "model = \"expand\"\ninterval_s = 0.08",
        "model = \"inflate\"\ninterval_s = 0.08",
        "case[3].model",
        "inflate",
    ),
    ("zero IPS", "count = 3", "count = 0", "ips.count", "got 0"),
    (
        "duplicate case names",
        "name = \"expand-te0.08\"",
        "name = \"expand-te0.01\"",
        "case[3].name",
        "expand-te0.01",
    ),
    (
        "stiffness not PSD",
        "torque_rot_n_m_per_rad = 50.0",
        "torque_rot_n_m_per_rad = -50.0",
        "expand.stiffness",
        "eigenvalue -5",
    ),
    (
        "damping not symmetric",
        "force_rot_n_s_per_rad = 0.0",
        "force_rot_n_s_per_rad = 1.0",
        "expand.damping",
        "symmetric",
    ),
    // Limits, each with its reason.
    (
        "too many IPS",
        "count = 3",
        "count = 1000",
        "ips.count",
        "above 64",
    ),
    (
        "horizon beyond the inertial frame",
        "interval_s = 0.4\nend_s = 2.0",
        "interval_s = 0.4\nend_s = 1.0e7",
        "case[1].end_s",
        "orbit rate",
    ),
    (
        "output step below time resolution",
        "output_step_s = 1.0e-3\n\n[[case]]\nname = \"unfold-te0.4\"",
        "output_step_s = 1.0e-12\n\n[[case]]\nname = \"unfold-te0.4\"",
        "case[0].output_step_s",
        "1e-12",
    ),
    (
        "too many rows",
        "interval_s = 0.4\nend_s = 2.0\noutput_step_s = 1.0e-3",
        "interval_s = 0.4\nend_s = 1000.0\noutput_step_s = 1.0e-7",
        "case[1].output_step_s",
        "rows",
    ),
    (
        "output step beyond the horizon",
        "output_step_s = 1.0e-3\n\n[[case]]\nname = \"unfold-te0.4\"",
        "output_step_s = 5.0\n\n[[case]]\nname = \"unfold-te0.4\"",
        "case[0].output_step_s",
        "no row after t = 0",
    ),
    (
        "event rows beyond bound",
        "event_step_s = 1.0e-5\nevent_window_s = 1.0e-3\n\n[[case]]",
        "event_step_s = 1.0e-9\nevent_window_s = 1.0e-2\n\n[[case]]",
        "case[2].event_step_s",
        "rows in each",
    ),
    // Physical consistency.
    (
        "pack CoM outside the pack",
        "com_lever_m = 0.25",
        "com_lever_m = 0.9",
        "unfold.com_lever_m",
        "outside the pack",
    ),
    (
        "stowed angle out of range",
        "stowed_angle_deg = 90.0",
        "stowed_angle_deg = 400.0",
        "unfold.stowed_angle_deg",
        "(−180, 180]",
    ),
    (
        "tie off the satellite",
        "tie_radius_m = 0.6",
        "tie_radius_m = 0.7",
        "expand.tie_radius_m",
        "off the satellite",
    ),
    (
        "stowed IPS inside the satellite",
        "stowed_radius_m = 0.62",
        "stowed_radius_m = 0.5",
        "expand.stowed_radius_m",
        "inside the satellite",
    ),
    (
        "tie shorter than the sphere",
        "tie_length_m = 0.3",
        "tie_length_m = 0.2",
        "expand.tie_length_m",
        "into the satellite",
    ),
    (
        "anchor not beyond the stowed CoM",
        "anchor_radius_m = 0.9",
        "anchor_radius_m = 0.61",
        "expand.anchor_radius_m",
        "never deploys",
    ),
    (
        "hinge spring given twice",
        "damping_per_s = 13.0",
        "damping_per_s = 13.0\ndamping_n_m_s_per_rad = 2.0",
        "unfold.damping_n_m_s_per_rad",
        "not both",
    ),
    (
        "hinge spring not given",
        "stiffness_per_s2 = 100.0",
        "",
        "unfold.stiffness_per_s2",
        "stiffness_n_m_per_rad",
    ),
];

#[test]
fn validation_accepts_the_physical_hinge_spring_and_warns_of_an_unresolving_step() {
    // k = I_h K and c = I_h Ξ give the same hinge law as K, Ξ.
    let s = Scenario::paper();
    let i_h = s.unfold_hinge_inertia_kg_m2();
    let text = PAPER_FIXTURE_TOML
        .replacen(
            "stiffness_per_s2 = 100.0",
            &format!("stiffness_n_m_per_rad = {}", 100.0 * i_h),
            1,
        )
        .replacen(
            "damping_per_s = 13.0",
            &format!("damping_n_m_s_per_rad = {}", 13.0 * i_h),
            1,
        );
    let p = Scenario::from_toml_str(&text, "physical.toml").unwrap();
    assert!((p.unfold.stiffness_per_s2 - 100.0).abs() < 1e-12);
    assert!((p.unfold.damping_per_s - 13.0).abs() < 1e-12);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let coarse = PAPER_FIXTURE_TOML.replacen("output_step_s = 1.0e-3", "output_step_s = 0.5", 1);
    let w = Scenario::from_toml_str(&coarse, "coarse.toml")
        .unwrap()
        .warnings;
    assert!(
        w.iter()
            .any(|x| x.contains("case[0].output_step_s") && x.contains("between rows")),
        "{w:?}"
    );
}

#[test]
fn every_bad_fixture_kind_names_its_field() {
    for (what, from, to, path, value) in BAD {
        assert!(
            PAPER_FIXTURE_TOML.contains(from),
            "{what}: the table's anchor `{from}` is not in the fixture"
        );
        let text = PAPER_FIXTURE_TOML.replacen(from, to, 1);
        let err = Scenario::from_toml_str(&text, "bad.toml")
            .expect_err(&format!("{what}: the bad fixture was accepted"));
        let msg = err.to_string();
        assert!(
            msg.starts_with("bad.toml"),
            "{what}: no file name in `{msg}`"
        );
        assert!(msg.contains(path), "{what}: `{msg}` does not name `{path}`");
        assert!(
            msg.contains(value),
            "{what}: `{msg}` does not show `{value}`"
        );
    }
}

#[test]
fn empty_and_missing_files_are_errors() {
    let err = Scenario::from_toml_str("  \n# only a comment\n", "empty.toml").unwrap_err();
    assert!(matches!(err, ScenarioError::Empty { .. }), "{err}");
    assert!(err.to_string().contains("empty.toml"));
    let err = Scenario::from_toml_file("/nonexistent/dir/x.toml").unwrap_err();
    assert!(err.to_string().contains("/nonexistent/dir/x.toml"), "{err}");
    let err = Scenario::paper().case("unfold-te9").unwrap_err();
    assert!(
        err.to_string().contains("unfold-te0.01"),
        "lists known cases: {err}"
    );
}

#[test]
fn full_psd_blocks_are_accepted() {
    // A full anisotropic translational block with symmetric coupling is a valid spring.
    let text = PAPER_FIXTURE_TOML
        .replacen(
            "force_disp_n_per_m = 150.0",
            "force_disp_n_per_m = [[150.0, 10.0, 0.0], [10.0, 120.0, 0.0], [0.0, 0.0, 90.0]]",
            1,
        )
        .replacen("force_rot_n_per_rad = 0.0", "force_rot_n_per_rad = 2.0", 1)
        .replacen("torque_disp_n = 0.0", "torque_disp_n = 2.0", 1);
    let s = Scenario::from_toml_str(&text, "aniso.toml").unwrap();
    assert_eq!(s.expand.stiffness[(0, 1)], 10.0);
    assert_eq!(s.expand.stiffness[(0, 3)], 2.0);
    assert_eq!(s.expand.stiffness[(3, 0)], 2.0);
}

#[test]
fn validation_overrides_set_fields_by_the_paths_errors_use() {
    let set = |list: &[&str]| {
        let o: Vec<Override> = list.iter().map(|t| Override::parse(t).unwrap()).collect();
        Scenario::from_toml_str_with(PAPER_FIXTURE_TOML, "paper.toml", &o)
    };
    let s = set(&[
        "case[unfold-te0.01].interval_s=0.05",
        "case[3].end_s=0.4",
        "satellite.omega0_rad_s[0]=8",
        "expand.shape=\"solid-sphere\"",
        "unfold.damping_per_s=10",
    ])
    .unwrap();
    assert_eq!(s.case("unfold-te0.01").unwrap().interval_s, 0.05);
    assert_eq!(s.cases[3].end_s, 0.4);
    assert_eq!(s.satellite.omega0_rad_s.x, 8.0);
    assert_eq!(s.unfold.damping_per_s, 10.0);
    assert!(s.source.contains("case[unfold-te0.01].interval_s=0.05"));
    // A path the fixture does not have, and a value validation refuses, name the path.
    for (bad, needle) in [
        ("case[nope].interval_s=1", "no entry named `nope`"),
        ("satellite.omega0_rad_s[5]=1", "beyond the 3 entries"),
        ("sattelite.mass_kg=1", "no `sattelite`"),
        ("ips.count=0", "ips.count"),
        ("unfold.damping_per_s=-1", "unfold.damping_per_s"),
        ("satellite.mass_kg=heavy", "satellite.mass_kg"),
    ] {
        let e = set(&[bad]).unwrap_err().to_string();
        assert!(e.contains(needle), "{bad}: {e}");
    }
    assert!(Override::parse("no-equals-sign").is_err());
}

#[test]
fn validation_per_ips_case_entries_and_dispersions() {
    let with_case = |extra: &str| {
        let text = PAPER_FIXTURE_TOML.replacen(
            "output_step_s = 1.0e-3\n\n[[case]]\nname = \"unfold-te0.4\"",
            &format!("output_step_s = 1.0e-3\n{extra}\n\n[[case]]\nname = \"unfold-te0.4\""),
            1,
        );
        Scenario::from_toml_str(&text, "ips.toml")
    };
    let s = with_case(
        "latch = true\n[[case.ips]]\nindex = 3\nstuck = true\n[[case.ips]]\nindex = 2\nrelease_delay_s = 0.05\nmass_kg = 2.5\nstiffness_scale = 0.5",
    )
    .unwrap();
    let c = &s.cases[0];
    assert!(c.latch);
    assert_eq!(c.release_times_s(3), vec![0.0, 0.01 + 0.05, f64::INFINITY]);
    assert_eq!(c.ips[1].mass_kg, 2.5);
    assert_eq!(c.ips[1].stiffness_scale, 0.5);
    assert!(c.ips[0].is_nominal(2.0) && c.is_off_nominal(2.0));
    for (extra, needle) in [
        ("[[case.ips]]\nindex = 4", "case[0].ips[0].index"),
        (
            "[[case.ips]]\nindex = 1\n[[case.ips]]\nindex = 1",
            "two entries",
        ),
        (
            "[[case.ips]]\nindex = 1\nmass_kg = 0.0",
            "case[0].ips[0].mass_kg",
        ),
        (
            "[[case.ips]]\nindex = 1\nstuck = true\nrelease_delay_s = 0.1",
            "never released",
        ),
        (
            "[[case.ips]]\nindex = 1\nrelease_delay_s = 5.0",
            "case[0].end_s",
        ),
        ("[[case.ips]]\nindex = 1\nspin = 3.0", "unknown field"),
    ] {
        let e = with_case(extra).unwrap_err().to_string();
        assert!(e.contains(needle), "{extra}: {e}");
    }
    // The fixture carries its own dispersion set at the end: judge these entries alone.
    let bare = spinsat_scenario::paper_fixture_without_dispersions();
    let stripped = Scenario::from_toml_str(bare, "bare.toml").unwrap();
    assert!(stripped.dispersions.is_empty() && !Scenario::paper().dispersions.is_empty());
    assert_eq!(
        (stripped.cases, stripped.flights, stripped.covers),
        (
            Scenario::paper().cases,
            Scenario::paper().flights,
            Scenario::paper().covers
        )
    );
    let disp = |text: &str| Scenario::from_toml_str(&format!("{bare}\n{text}"), "mc.toml");
    let s = disp(
        "[[dispersion]]\npath = \"ips[*].mass_kg\"\nnormal = { sigma = 0.05, relative = true, clip_sigma = 3.0 }\n[[dispersion]]\npath = \"unfold.stiffness_per_s2\"\nuniform = [90.0, 110.0]",
    )
    .unwrap();
    assert_eq!(s.dispersions.len(), 2);
    assert!(s.dispersions[0].per_ips() && !s.dispersions[1].per_ips());
    for (text, needle) in [
        (
            "[[dispersion]]\npath = \"ips[*].radius\"\nuniform = [0.0, 1.0]",
            "not a per-IPS field",
        ),
        (
            "[[dispersion]]\npath = \"ips.mass_kg\"\nuniform = [2.0, 1.0]",
            "is empty",
        ),
        (
            "[[dispersion]]\npath = \"ips.mass_kg\"\nnormal = { sigma = -1.0 }",
            "dispersion[0].normal.sigma",
        ),
        ("[[dispersion]]\npath = \"ips.mass_kg\"", "missing"),
    ] {
        let e = disp(text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text}: {e}");
    }
}

/// A parsed fixture with changes gives the scenario and the messages of its text with the
/// same changes: the studies build their scenarios from the parsed table.
#[test]
fn validation_of_a_parsed_fixture_equals_that_of_its_text() {
    let doc = toml::Value::Table(PAPER_FIXTURE_TOML.parse().unwrap());
    let ok = [
        Override::parse("unfold.damping_per_s=6.5").unwrap(),
        Override::parse("case[unfold-te0.01].interval_s=0.05").unwrap(),
        Override::parse("satellite.omega0_rad_s[1]=0.01").unwrap(),
    ];
    let from_text = Scenario::from_toml_str_with(PAPER_FIXTURE_TOML, "paper.toml", &ok).unwrap();
    let from_doc = Scenario::from_toml_value_with(&doc, "paper.toml", &ok).unwrap();
    assert_eq!(from_doc, from_text);
    assert_eq!(
        Scenario::from_toml_value_with(&doc, "paper.toml", &[]).unwrap(),
        Scenario::from_toml_str(PAPER_FIXTURE_TOML, "paper.toml").unwrap()
    );
    for bad in [
        "unfold.damping_per_s=-1",
        "unfold.nope=1",
        "case[unfold-te0.01].end_s=1e-9",
    ] {
        let o = [Override::parse(bad).unwrap()];
        let t = Scenario::from_toml_str_with(PAPER_FIXTURE_TOML, "paper.toml", &o).unwrap_err();
        let d = Scenario::from_toml_value_with(&doc, "paper.toml", &o).unwrap_err();
        assert_eq!(d.to_string(), t.to_string(), "{bad}");
    }
}
