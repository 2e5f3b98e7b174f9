//! The whole flight in the fixture (docs/physics.md §11): `[[cover]]` entries and the
//! stages of a `[[flight]]`, parsed into the scenario, and every bad value rejected with its
//! field path.

use approx::assert_relative_eq;
use spinsat_scenario::{PAPER_FIXTURE_TOML, Scenario};

#[test]
fn flight_the_embedded_fixture_has_covers_and_flights_apart_from_the_cases() {
    let s = Scenario::paper();
    assert_eq!(s.covers.len(), 3);
    let names: Vec<_> = s.flights.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["flight-unfold", "flight-expand"]);
    assert!(s.cases.iter().all(|c| !c.is_flight()));
    let f = s.case("flight-unfold").unwrap();
    let plan = f.flight.as_ref().unwrap();
    assert_eq!(plan.separation_s, vec![0.5, 0.7, 0.9]);
    // Releases start at the deployment: 1.5 s + k·te.
    let r = f.release_times_s(3);
    assert_eq!(r[0], 1.5);
    assert_relative_eq!(r[2], 1.52, epsilon = 1e-15);
    // Cover 2 sits over IPS 2: its CoM is the IPS-frame CoM turned by the azimuth 120°.
    let (mp, com) = s.cover_mass_properties(1);
    assert_relative_eq!(com, s.ips.radial(1) * 0.66, epsilon = 1e-15);
    assert_relative_eq!(s.cover_separation_direction(1), s.ips.radial(1));
    // The panel's moment about its normal e_k is the same in any frame.
    let n = s.ips.radial(1);
    assert_relative_eq!(n.dot(&(mp.inertia_kg_m2 * n)), 0.0416667, epsilon = 1e-12);
    assert_relative_eq!(mp.inertia_kg_m2[(0, 0)], 0.0150002, epsilon = 1e-15);
    let e = s.case("no-such").unwrap_err().to_string();
    assert!(e.contains("flight-expand"), "{e}");
}

#[test]
fn flight_bad_covers_and_stages_name_their_fields() {
    let bad = [
        (
            "index = 3\nmass_kg = 0.5",
            "index = 2\nmass_kg = 0.5",
            "cover[2].index",
        ),
        (
            "index = 3\nmass_kg = 0.5",
            "index = 4\nmass_kg = 0.5",
            "cover[2].index",
        ),
        (
            "index = 1\nmass_kg = 0.5",
            "index = 1\nmass_kg = -0.5",
            "cover[0].mass_kg",
        ),
        (
            "index = 1\nmass_kg = 0.5\ncom_m = [0.0, 0.66, 0.0]",
            "index = 1\nmass_kg = 0.5\ncom_m = [0.0, -0.66, 0.0]",
            "cover[0].com_m[1]",
        ),
        (
            "index = 1\nmass_kg = 0.5\ncom_m = [0.0, 0.66, 0.0]\ninertia_kg_m2 = [[0.0150002, 0.0, 0.0]",
            "index = 1\nmass_kg = 0.5\ncom_m = [0.0, 0.66, 0.0]\ninertia_kg_m2 = [[0.0850002, 0.0, 0.0]",
            "triangle inequality",
        ),
        (
            "separation_speed_m_s = 0.5\n\n[[cover]]\nindex = 2",
            "separation_speed_m_s = -0.5\n\n[[cover]]\nindex = 2",
            "cover[0].separation_speed_m_s",
        ),
        (
            "separation_s = [0.5, 0.7, 0.9]\ndeploy_s = 1.5\ninterval_s = 0.01\nend_s = 60.0\noutput_step_s = 5.0e-3\n\n",
            "separation_s = [0.5, 0.7]\ndeploy_s = 1.5\ninterval_s = 0.01\nend_s = 60.0\noutput_step_s = 5.0e-3\n\n",
            "flight[0].separation_s",
        ),
        (
            "separation_s = [0.5, 0.7, 0.9]\ndeploy_s = 1.5\ninterval_s = 0.01\nend_s = 60.0\noutput_step_s = 5.0e-3\n\n",
            "separation_s = [0.5, 0.4, 0.9]\ndeploy_s = 1.5\ninterval_s = 0.01\nend_s = 60.0\noutput_step_s = 5.0e-3\n\n",
            "flight[0].separation_s[1]",
        ),
        (
            "separation_s = [0.5, 0.7, 0.9]\ndeploy_s = 1.5\ninterval_s = 0.01\nend_s = 60.0\noutput_step_s = 5.0e-3\n\n",
            "separation_s = [0.5, 0.7, 1.9]\ndeploy_s = 1.5\ninterval_s = 0.01\nend_s = 60.0\noutput_step_s = 5.0e-3\n\n",
            "not before the deployment",
        ),
        (
            "deploy_s = 1.5\ninterval_s = 0.01\nend_s = 60.0\noutput_step_s = 5.0e-3\n\n",
            "deploy_s = 61.5\ninterval_s = 0.01\nend_s = 60.0\noutput_step_s = 5.0e-3\n\n",
            "flight[0].end_s",
        ),
        (
            "name = \"flight-expand\"",
            "name = \"unfold-te0.01\"",
            "also case[0]",
        ),
        (
            "name = \"unfold-te0.4\"\nmodel = \"unfold\"\ninterval_s = 0.4",
            "name = \"unfold-te0.4\"\nmodel = \"unfold\"\ndeploy_s = 1.0\ninterval_s = 0.4",
            "case[1].deploy_s",
        ),
        (
            "name = \"flight-expand\"\nmodel = \"expand\"",
            "name = \"flight-expand\"\nmodel = \"expand\"\nlatch = true",
            "flight[1].latch",
        ),
    ];
    for (from, to, needle) in bad {
        assert!(
            PAPER_FIXTURE_TOML.contains(from),
            "anchor `{from}` not in the fixture"
        );
        let text = PAPER_FIXTURE_TOML.replacen(from, to, 1);
        let e = Scenario::from_toml_str(&text, "bad.toml")
            .expect_err(&format!("accepted: {to}"))
            .to_string();
        assert!(e.contains(needle), "{to}: `{e}` does not name `{needle}`");
    }
    // A latch needs a hinge that starts away from its deployed pose.
    let text = PAPER_FIXTURE_TOML
        .replacen("stowed_angle_deg = 90.0", "stowed_angle_deg = 0.0", 1)
        .replacen(
            "name = \"unfold-te0.4\"\nmodel = \"unfold\"",
            "name = \"unfold-te0.4\"\nmodel = \"unfold\"\nlatch = true",
            1,
        );
    let e = Scenario::from_toml_str(&text, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("case[1].latch"), "{e}");
}
