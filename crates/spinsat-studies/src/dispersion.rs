//! The draws of a Monte Carlo run: every `[[dispersion]]` of the fixture expanded into the
//! fields it changes (once, or once per IPS for `ips[*].…`), drawn from a generator that
//! depends only on (seed, run index): ChaCha8 seeded from the study's seed, one stream per
//! run (`set_stream(run)`). So a run's values do not depend on how many runs, shards or
//! threads there are, and any run can be drawn again alone.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use spinsat_scenario::{Case, Dispersion, Law, Override, Scenario};

use crate::fixture::Fixture;

/// One drawn field.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Its column name in the run table: the declared path for a global field
    /// (`satellite.mass_kg`), `ips<k>.<field>` for a per-IPS one (k from 1).
    pub name: String,
    /// The field path the value is applied at (`case[NAME].ips[k−1].<field>` per IPS).
    pub path: String,
    /// How it is drawn.
    pub law: Law,
    /// The value the law is centred on: the fixture's, or the case's for a per-IPS field.
    pub nominal: f64,
    /// For a per-IPS mass that the case does not set: the column of the drawn global
    /// `ips.mass_kg`, which is then its nominal (lot mean, then unit-to-unit scatter).
    pub nominal_from: Option<usize>,
    /// The declaration it comes from (index into the fixture's `[[dispersion]]`).
    pub dispersion: usize,
}

/// Why the declared dispersions cannot be drawn.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("dispersion[{index}] (`{path}`): {message}")]
pub struct PlanError {
    /// Index of the declaration.
    pub index: usize,
    /// Its path.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

/// Most normal draws beyond `clip_sigma` before a draw gives up (a clip of 0.01σ keeps
/// one draw in 125).
const MAX_REDRAWS: usize = 100_000;

/// The fields a study draws and how, in the fixture's order.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The drawn fields.
    pub columns: Vec<Column>,
    /// The declarations.
    pub dispersions: Vec<Dispersion>,
}

impl Plan {
    /// The plan of `dispersions` for `case` of `fixture` (whose validated scenario is
    /// `scenario`). Returns the fixture to draw on: with one `[[case.ips]]` entry per IPS
    /// when a field is drawn per IPS, so that `case[NAME].ips[k]` is IPS k + 1.
    pub fn new(
        fixture: &Fixture,
        scenario: &Scenario,
        case: &Case,
        dispersions: &[Dispersion],
    ) -> Result<(Plan, Fixture), PlanError> {
        let n = scenario.ips.count;
        let per_ips = dispersions.iter().any(Dispersion::per_ips);
        let prepared = if per_ips {
            fixture
                .with_ips_entries(&case.name, n)
                .map_err(|e| PlanError {
                    index: dispersions
                        .iter()
                        .position(Dispersion::per_ips)
                        .unwrap_or(0),
                    path: e.path.clone(),
                    message: e.message,
                })?
        } else {
            fixture.clone()
        };
        let mut columns: Vec<Column> = Vec::new();
        for (i, d) in dispersions.iter().enumerate() {
            let err = |message: String| PlanError {
                index: i,
                path: d.path.clone(),
                message,
            };
            if let Some(j) = dispersions[..i].iter().position(|e| e.path == d.path) {
                return Err(err(format!(
                    "the field is declared twice (also dispersion[{j}])"
                )));
            }
            if let Some(field) = d.path.strip_prefix("ips[*].") {
                for k in 0..n {
                    let ips = &case.ips[k];
                    let nominal = match field {
                        "release_delay_s" => {
                            if ips.stuck {
                                // A stuck IPS is never released: nothing to delay.
                                continue;
                            }
                            ips.release_delay_s
                        }
                        "stiffness_scale" => ips.stiffness_scale,
                        "damping_scale" => ips.damping_scale,
                        "mass_kg" => ips.mass_kg,
                        other => return Err(err(format!("`{other}` is not a per-IPS field"))),
                    };
                    let nominal_from = (field == "mass_kg"
                        && !fixture.ips_entry_has(&case.name, k, "mass_kg"))
                    .then(|| columns.iter().position(|c| c.name == "ips.mass_kg"))
                    .flatten();
                    columns.push(Column {
                        name: format!("ips{}.{field}", k + 1),
                        path: format!("case[{}].ips[{k}].{field}", case.name),
                        law: d.law,
                        nominal,
                        nominal_from,
                        dispersion: i,
                    });
                }
            } else {
                let nominal = prepared.number(&d.path).map_err(|e| err(e.message))?;
                columns.push(Column {
                    name: d.path.clone(),
                    path: d.path.clone(),
                    law: d.law,
                    nominal,
                    nominal_from: None,
                    dispersion: i,
                });
            }
        }
        // A per-IPS mass declared before the global one still takes the global draw.
        if let Some(g) = columns.iter().position(|c| c.name == "ips.mass_kg") {
            for k in 0..n {
                if !fixture.ips_entry_has(&case.name, k, "mass_kg")
                    && let Some(c) = columns
                        .iter_mut()
                        .find(|c| c.name == format!("ips{}.mass_kg", k + 1))
                {
                    c.nominal_from = Some(g);
                }
            }
        }
        Ok((
            Plan {
                columns,
                dispersions: dispersions.to_vec(),
            },
            prepared,
        ))
    }

    /// The generator of run `run` of a study seeded `seed`.
    pub fn rng(seed: u64, run: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(run);
        rng
    }

    /// The values of run `run` of a study seeded `seed`, one per column.
    pub fn draw(&self, seed: u64, run: u64) -> Result<Vec<f64>, String> {
        let mut rng = Plan::rng(seed, run);
        // The unit draws first, in column order (a column's draw never depends on another
        // column's value), then the values.
        let mut unit = Vec::with_capacity(self.columns.len());
        for c in &self.columns {
            unit.push(match c.law {
                Law::Normal { clip_sigma, .. } => {
                    let mut tries = 0;
                    loop {
                        let z: f64 = rng.sample(StandardNormal);
                        if clip_sigma.is_none_or(|k| z.abs() <= k) {
                            break z;
                        }
                        tries += 1;
                        if tries >= MAX_REDRAWS {
                            return Err(format!(
                                "{}: no normal draw within clip_sigma = {} in {MAX_REDRAWS} tries",
                                c.name,
                                clip_sigma.unwrap_or(f64::NAN)
                            ));
                        }
                    }
                }
                Law::Uniform { .. } => rng.random::<f64>(),
            });
        }
        let value = |c: &Column, nominal: f64, u: f64| match c.law {
            Law::Normal {
                sigma, relative, ..
            } => {
                if relative {
                    nominal * (1.0 + sigma * u)
                } else {
                    nominal + sigma * u
                }
            }
            Law::Uniform { low, high } => low + (high - low) * u,
        };
        let mut out: Vec<f64> = self
            .columns
            .iter()
            .zip(&unit)
            .map(|(c, u)| value(c, c.nominal, *u))
            .collect();
        for (i, c) in self.columns.iter().enumerate() {
            if let Some(g) = c.nominal_from {
                out[i] = value(c, out[g], unit[i]);
            }
        }
        Ok(out)
    }

    /// The changes that apply `values` (one per column).
    pub fn overrides(&self, values: &[f64]) -> Vec<Override> {
        self.columns
            .iter()
            .zip(values)
            .map(|(c, v)| Override::number(c.path.clone(), *v))
            .collect()
    }

    /// The law of a declaration in words (`normal σ = 3 % of nominal, clipped at 3σ`).
    pub fn law_text(law: &Law) -> String {
        match *law {
            Law::Normal {
                sigma,
                relative,
                clip_sigma,
            } => {
                let s = if relative {
                    format!("normal, σ = {} % of nominal", sigma * 100.0)
                } else {
                    format!("normal, σ = {sigma}")
                };
                match clip_sigma {
                    Some(c) => format!("{s}, redrawn beyond {c}σ"),
                    None => s,
                }
            }
            Law::Uniform { low, high } => format!("uniform on [{low}, {high}]"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spinsat_scenario::PAPER_FIXTURE_NAME;

    fn plan(extra: &str) -> Plan {
        let text = format!(
            "{}\n{extra}",
            spinsat_scenario::paper_fixture_without_dispersions()
        );
        let f = Fixture::new(&text, PAPER_FIXTURE_NAME, &[]).unwrap();
        let s = f.scenario(&[]).unwrap();
        let c = s.case("unfold-te0.01").unwrap().clone();
        Plan::new(&f, &s, &c, &s.dispersions).unwrap().0
    }

    const TWO: &str = r#"
[[dispersion]]
path = "satellite.mass_kg"
normal = { sigma = 0.01, relative = true, clip_sigma = 3.0 }
[[dispersion]]
path = "ips[*].release_delay_s"
uniform = [0.0, 0.002]
"#;

    #[test]
    fn a_runs_draws_depend_only_on_the_seed_and_its_index() {
        let p = plan(TWO);
        assert_eq!(p.columns.len(), 4);
        assert_eq!(p.columns[1].name, "ips1.release_delay_s");
        assert_eq!(
            p.columns[3].path,
            "case[unfold-te0.01].ips[2].release_delay_s"
        );
        let a = p.draw(7, 12).unwrap();
        assert_eq!(a, p.draw(7, 12).unwrap());
        assert_ne!(a, p.draw(7, 13).unwrap());
        assert_ne!(a, p.draw(8, 12).unwrap());
        // Declaring another field after these leaves their draws as they were.
        let q = plan(&format!(
            "{TWO}\n[[dispersion]]\npath = \"unfold.damping_per_s\"\nuniform = [10.0, 16.0]\n"
        ));
        assert_eq!(q.draw(7, 12).unwrap()[..4], a[..]);
        assert!((0.0..0.002).contains(&a[1]));
        assert!((a[0] / 150.0 - 1.0).abs() <= 0.03);
    }

    #[test]
    fn normal_draws_have_their_sigma_and_stay_inside_the_clip() {
        let p = plan(
            "[[dispersion]]\npath = \"satellite.mass_kg\"\nnormal = { sigma = 2.0, clip_sigma = 1.5 }\n",
        );
        let x: Vec<f64> = (0..4000)
            .map(|i| p.draw(1, i).unwrap()[0] - 150.0)
            .collect();
        assert!(x.iter().all(|d| d.abs() <= 3.0));
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let sd = (x.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt();
        // A normal truncated at ±1.5σ has a standard deviation of 0.7370σ.
        assert!((sd / 2.0 - 0.737).abs() < 0.02, "sd {sd}");
        assert!(mean.abs() < 0.05, "mean {mean}");
    }

    #[test]
    fn per_ips_masses_scatter_about_the_drawn_lot_mass() {
        let p = plan(
            "[[dispersion]]\npath = \"ips[*].mass_kg\"\nnormal = { sigma = 0.001, relative = true }\n[[dispersion]]\npath = \"ips.mass_kg\"\nuniform = [3.0, 4.0]\n",
        );
        let v = p.draw(3, 0).unwrap();
        let g = v[3];
        assert!((3.0..4.0).contains(&g));
        for m in &v[..3] {
            assert!((m / g - 1.0).abs() < 0.005, "{m} against {g}");
        }
    }

    #[test]
    fn a_field_declared_twice_or_missing_is_refused_by_name() {
        let text = format!(
            "{}\n[[dispersion]]\npath = \"unfold.nope\"\nuniform = [0.0, 1.0]\n",
            spinsat_scenario::paper_fixture_without_dispersions()
        );
        let f = Fixture::new(&text, "t", &[]).unwrap();
        let s = f.scenario(&[]).unwrap();
        let c = s.case("unfold-te0.01").unwrap().clone();
        let e = Plan::new(&f, &s, &c, &s.dispersions)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("dispersion[0] (`unfold.nope`): no `nope` in the fixture"),
            "{e}"
        );
        let twice = format!(
            "{}\n[[dispersion]]\npath = \"ips.mass_kg\"\nuniform = [1.0, 2.0]\n[[dispersion]]\npath = \"ips.mass_kg\"\nuniform = [1.0, 3.0]\n",
            spinsat_scenario::paper_fixture_without_dispersions()
        );
        let f = Fixture::new(&twice, "t", &[]).unwrap();
        let s = f.scenario(&[]).unwrap();
        let e = Plan::new(&f, &s, &c, &s.dispersions)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("dispersion[1]") && e.contains("declared twice"),
            "{e}"
        );
    }
}
