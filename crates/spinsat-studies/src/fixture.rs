//! The fixture a study varies: its text (with `--set` applied once), the value a field
//! path names in it, and the `[[case.ips]]` entries a per-IPS change needs.
//!
//! Field paths are those of `spinsat_scenario::Override` (the ones validation messages
//! use): keys separated by `.`, an index or a case name in brackets —
//! `satellite.omega0_rad_s[1]`, `case[unfold-te0.01].interval_s`. The scenario crate
//! applies a path; reading the value at a path (for the nominal of a dispersion, the
//! check that a swept field exists and is a number) is done here on the same syntax.

use spinsat_scenario::{Override, Scenario, ScenarioError, field, set_field};
use toml::{Table, Value};

/// A fixture as a study uses it: the text every point or run starts from, and how it is
/// named in messages.
#[derive(Clone, Debug, PartialEq)]
pub struct Fixture {
    /// The fixture text (TOML), with the base changes already written into it.
    pub text: String,
    /// How it is named in messages (`<embedded fixtures/paper.toml>`, a path).
    pub label: String,
    /// The parsed text.
    doc: Value,
}

/// A field path that does not name a numeric field of the fixture.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("`{path}`: {message}")]
pub struct PathError {
    /// The path.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl Fixture {
    /// `text` named `label`, with `base` changes (`--set`) applied and validated.
    pub fn new(text: &str, label: &str, base: &[Override]) -> Result<Fixture, ScenarioError> {
        Scenario::from_toml_str_with(text, label, base)?;
        let mut doc: Value =
            Value::Table(text.parse::<Table>().map_err(|e| ScenarioError::Field {
                file: label.into(),
                path: "(syntax)".into(),
                message: e.to_string(),
            })?);
        for o in base {
            set_field(&mut doc, &o.path, o.value.clone()).map_err(|message| {
                ScenarioError::Field {
                    file: format!("{label} with --set"),
                    path: o.path.clone(),
                    message,
                }
            })?;
        }
        let text = if base.is_empty() {
            text.to_string()
        } else {
            toml::to_string(&doc).map_err(|e| ScenarioError::Field {
                file: label.into(),
                path: "--set".into(),
                message: e.to_string(),
            })?
        };
        let label = if base.is_empty() {
            label.to_string()
        } else {
            format!(
                "{label} with {}",
                base.iter()
                    .map(|o| format!("{}={}", o.path, o.value))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        Ok(Fixture { text, label, doc })
    }

    /// The validated scenario with `overrides` applied (in order).
    pub fn scenario(&self, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_value_with(&self.doc, &self.label, overrides)
    }

    /// The number at `path` (an integer reads as a float).
    pub fn number(&self, path: &str) -> Result<f64, PathError> {
        let err = |message: String| PathError {
            path: path.into(),
            message,
        };
        match field(&self.doc, path).map_err(err)? {
            Value::Float(x) => Ok(*x),
            Value::Integer(i) => Ok(*i as f64),
            other => Err(err(format!(
                "is not a number but {} `{other}`",
                other.type_str()
            ))),
        }
    }

    /// A copy in which case `case` has one `[[case.ips]]` entry per IPS, in IPS order
    /// (`index = 1 … n`; entries the fixture has are kept as they are, the missing ones
    /// added with only their index), so that `case[NAME].ips[k]` is IPS k + 1.
    pub fn with_ips_entries(&self, case: &str, n: usize) -> Result<Fixture, PathError> {
        let err = |message: String| PathError {
            path: format!("case[{case}].ips"),
            message,
        };
        let mut doc = self.doc.clone();
        let cases = doc
            .get_mut("case")
            .and_then(Value::as_array_mut)
            .ok_or_else(|| err("the fixture has no [[case]]".into()))?;
        let entry = cases
            .iter_mut()
            .find(|c| c.get("name").and_then(Value::as_str) == Some(case))
            .and_then(Value::as_table_mut)
            .ok_or_else(|| err(format!("no case named `{case}`")))?;
        let old = match entry.remove("ips") {
            None => Vec::new(),
            Some(Value::Array(a)) => a,
            Some(other) => return Err(err(format!("is {}, not an array", other.type_str()))),
        };
        let mut ips = Vec::with_capacity(n);
        for k in 1..=n {
            let found = old
                .iter()
                .find(|e| e.get("index").and_then(Value::as_integer) == Some(k as i64));
            ips.push(found.cloned().unwrap_or_else(|| {
                let mut t = Table::new();
                t.insert("index".into(), Value::Integer(k as i64));
                Value::Table(t)
            }));
        }
        if let Some(stray) = old.iter().find(|e| {
            !e.get("index")
                .and_then(Value::as_integer)
                .is_some_and(|i| i >= 1 && i <= n as i64)
        }) {
            return Err(err(format!(
                "an entry is not an IPS of this scenario: {stray}"
            )));
        }
        entry.insert("ips".into(), Value::Array(ips));
        let text = toml::to_string(&doc).map_err(|e| err(e.to_string()))?;
        Ok(Fixture {
            text,
            label: self.label.clone(),
            doc,
        })
    }

    /// Whether the `[[case.ips]]` entry of IPS `k` (0-based) of case `case` gives `field`.
    pub fn ips_entry_has(&self, case: &str, k: usize, field: &str) -> bool {
        self.doc
            .get("case")
            .and_then(Value::as_array)
            .and_then(|cs| {
                cs.iter()
                    .find(|c| c.get("name").and_then(Value::as_str) == Some(case))
            })
            .and_then(|c| c.get("ips"))
            .and_then(Value::as_array)
            .and_then(|a| {
                a.iter()
                    .find(|e| e.get("index").and_then(Value::as_integer) == Some(k as i64 + 1))
            })
            .is_some_and(|e| e.get(field).is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spinsat_scenario::{PAPER_FIXTURE_NAME, PAPER_FIXTURE_TOML};

    fn paper() -> Fixture {
        Fixture::new(PAPER_FIXTURE_TOML, PAPER_FIXTURE_NAME, &[]).unwrap()
    }

    #[test]
    fn numbers_are_read_by_the_validation_paths() {
        let f = paper();
        assert_eq!(f.number("satellite.mass_kg").unwrap(), 150.0);
        assert_eq!(f.number("satellite.omega0_rad_s[1]").unwrap(), 0.03);
        assert_eq!(f.number("case[unfold-te0.4].interval_s").unwrap(), 0.4);
        assert_eq!(f.number("case[1].interval_s").unwrap(), 0.4);
        assert_eq!(f.number("ips.count").unwrap(), 3.0);
        let e = f.number("satellite.mass").unwrap_err();
        assert!(e.to_string().contains("no `mass` in the fixture"), "{e}");
        let e = f.number("expand.shape").unwrap_err();
        assert!(e.to_string().contains("not a number"), "{e}");
        let e = f.number("case[nope].interval_s").unwrap_err();
        assert!(e.to_string().contains("no entry named `nope`"), "{e}");
    }

    #[test]
    fn base_changes_are_written_into_the_text() {
        let base = [Override::parse("unfold.damping_per_s=6.5").unwrap()];
        let f = Fixture::new(PAPER_FIXTURE_TOML, PAPER_FIXTURE_NAME, &base).unwrap();
        assert_eq!(f.number("unfold.damping_per_s").unwrap(), 6.5);
        assert_eq!(f.scenario(&[]).unwrap().unfold.damping_per_s, 6.5);
        assert!(f.label.contains("unfold.damping_per_s=6.5"));
        let bad = [Override::parse("unfold.damping_per_s=-1").unwrap()];
        let e = Fixture::new(PAPER_FIXTURE_TOML, PAPER_FIXTURE_NAME, &bad).unwrap_err();
        assert!(e.to_string().contains("unfold.damping_per_s"), "{e}");
    }

    #[test]
    fn ips_entries_are_added_in_ips_order_and_kept() {
        let text = PAPER_FIXTURE_TOML.replacen(
            "name = \"unfold-te0.4\"",
            "name = \"unfold-te0.4\"\nips = [{ index = 3, stiffness_scale = 0.5 }]",
            1,
        );
        let f = Fixture::new(&text, "t", &[]).unwrap();
        let g = f.with_ips_entries("unfold-te0.4", 3).unwrap();
        let s = g
            .scenario(&[Override::number("case[unfold-te0.4].ips[0].mass_kg", 2.5)])
            .unwrap();
        let c = s.case("unfold-te0.4").unwrap();
        assert_eq!(c.ips[0].mass_kg, 2.5);
        assert_eq!(c.ips[2].stiffness_scale, 0.5);
        assert_eq!(c.ips[1].mass_kg, 2.0);
        assert!(g.ips_entry_has("unfold-te0.4", 2, "stiffness_scale"));
        assert!(!g.ips_entry_has("unfold-te0.4", 0, "mass_kg"));
    }
}
