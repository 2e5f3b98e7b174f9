//! Changing fixture fields by their path, without editing the file: `--set PATH=VALUE` on
//! the command line, the parameters of a sweep, the draws of a Monte Carlo run. The path
//! is the one validation messages use — `satellite.mass_kg`, `unfold.damping_per_s`,
//! `expand.stop.damping_n_s_per_m`, `satellite.omega0_rad_s[0]`, `case[1].interval_s` —
//! and a case may be named instead of numbered: `case[unfold-te0.01].interval_s`. The
//! changed fixture is validated like a file.

use toml::{Table, Value};

use super::Scenario;
use super::raw::RawScenario;
use super::validate::validate;
use crate::error::ScenarioError;
use crate::fmt::num;

/// One change: a field path and the TOML value to put there.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The field path.
    pub path: String,
    /// The value, as TOML (a number, a string, a boolean or an array).
    pub value: Value,
}

impl Override {
    /// A numeric change.
    pub fn number(path: impl Into<String>, value: f64) -> Override {
        Override {
            path: path.into(),
            value: Value::Float(value),
        }
    }

    /// `PATH=VALUE`, VALUE in TOML syntax (`0.02`, `"solid-sphere"`, `[1.0, 0.0, 0.0]`);
    /// a bare word that is not TOML is taken as a string.
    pub fn parse(text: &str) -> Result<Override, ScenarioError> {
        let bad = |message: String| ScenarioError::Field {
            file: "--set".into(),
            path: text.into(),
            message,
        };
        let (path, value) = text
            .split_once('=')
            .ok_or_else(|| bad("expected PATH=VALUE, e.g. unfold.damping_per_s=10".into()))?;
        let (path, value) = (path.trim(), value.trim());
        if path.is_empty() {
            return Err(bad("the field path is empty".into()));
        }
        let parsed: Result<Table, _> = format!("x = {value}").parse();
        let value = match parsed {
            Ok(mut t) => t.remove("x").unwrap_or(Value::String(value.into())),
            Err(_) => Value::String(value.into()),
        };
        Ok(Override {
            path: path.into(),
            value,
        })
    }
}

/// A value as a person writes it: numbers by [`num`], the rest as TOML.
fn shown(v: &Value) -> String {
    match v {
        Value::Float(x) => num(*x),
        Value::Array(a) => format!("[{}]", a.iter().map(shown).collect::<Vec<_>>().join(", ")),
        other => other.to_string(),
    }
}

/// A step of a field path: a key, or an index or case name in brackets.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(String),
}

fn steps(path: &str) -> Option<Vec<Step>> {
    let mut out = Vec::new();
    let mut rest = path;
    while !rest.is_empty() {
        rest = rest.strip_prefix('.').unwrap_or(rest);
        if let Some(r) = rest.strip_prefix('[') {
            let end = r.find(']')?;
            out.push(Step::Index(r[..end].to_string()));
            rest = &r[end + 1..];
        } else {
            let end = rest.find(['.', '[']).unwrap_or(rest.len());
            if end == 0 {
                return None;
            }
            out.push(Step::Key(rest[..end].to_string()));
            rest = &rest[end..];
        }
    }
    (!out.is_empty()).then_some(out)
}

/// The value at a field `path` of a parsed fixture (`unfold.damping_per_s`,
/// `case[unfold-te0.01].end_s`, `satellite.omega0_rad_s[1]`: keys separated by `.`, array
/// indices or case names in `[]`), or why there is none, in the words `--set` uses.
pub fn field<'v>(root: &'v Value, path: &str) -> Result<&'v Value, String> {
    let steps = steps(path).ok_or("not a field path (keys separated by `.`, indices in `[]`)")?;
    let mut cur = root;
    for s in &steps {
        cur = match (s, cur) {
            (Step::Key(k), Value::Table(t)) => {
                t.get(k).ok_or_else(|| format!("no `{k}` in the fixture"))?
            }
            (Step::Index(ix), Value::Array(a)) => match ix.parse::<usize>() {
                Ok(j) => a
                    .get(j)
                    .ok_or_else(|| format!("index {j} is beyond the {} entries", a.len()))?,
                Err(_) => a
                    .iter()
                    .find(|v| v.get("name").and_then(Value::as_str) == Some(ix.as_str()))
                    .ok_or_else(|| format!("no entry named `{ix}`"))?,
            },
            (Step::Key(k), _) => return Err(format!("`{k}`: not inside a table")),
            (Step::Index(ix), _) => return Err(format!("[{ix}]: not an array")),
        };
    }
    Ok(cur)
}

/// Put `value` at a field `path` of a parsed fixture (the paths of [`field`]; the last key
/// of a table may be new), or say why it cannot go there.
pub fn set_field(root: &mut Value, path: &str, value: Value) -> Result<(), String> {
    let steps = steps(path).ok_or("not a field path (keys separated by `.`, indices in `[]`)")?;
    let mut cur = root;
    for (i, s) in steps.iter().enumerate() {
        let last = i + 1 == steps.len();
        match (s, cur) {
            (Step::Key(k), Value::Table(t)) => {
                if last {
                    t.insert(k.clone(), value);
                    return Ok(());
                }
                cur = t
                    .get_mut(k)
                    .ok_or_else(|| format!("no `{k}` in the fixture"))?;
            }
            (Step::Index(ix), Value::Array(a)) => {
                let n = a.len();
                let slot = match ix.parse::<usize>() {
                    Ok(j) => a
                        .get_mut(j)
                        .ok_or_else(|| format!("index {j} is beyond the {n} entries"))?,
                    Err(_) => a
                        .iter_mut()
                        .find(|v| v.get("name").and_then(Value::as_str) == Some(ix.as_str()))
                        .ok_or_else(|| format!("no entry named `{ix}`"))?,
                };
                if last {
                    *slot = value;
                    return Ok(());
                }
                cur = slot;
            }
            (Step::Key(k), _) => return Err(format!("`{k}`: not inside a table")),
            (Step::Index(ix), _) => return Err(format!("[{ix}]: not an array")),
        }
    }
    Ok(())
}

/// Apply `overrides` to `doc` in order; the fixture's name with the changes, for messages
/// (`file` itself when there are none).
fn apply(doc: &mut Value, file: &str, overrides: &[Override]) -> Result<String, ScenarioError> {
    for o in overrides {
        set_field(doc, &o.path, o.value.clone()).map_err(|message| ScenarioError::Field {
            file: format!("{file} with --set"),
            path: o.path.clone(),
            message,
        })?;
    }
    Ok(if overrides.is_empty() {
        file.to_string()
    } else {
        format!(
            "{file} with {}",
            overrides
                .iter()
                .map(|o| format!("{}={}", o.path, shown(&o.value)))
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

impl Scenario {
    /// Parse `text`, apply `overrides` in order, and validate the result (`file` names it
    /// in messages). A path the fixture does not have is an error naming it.
    pub fn from_toml_str_with(
        text: &str,
        file: &str,
        overrides: &[Override],
    ) -> Result<Scenario, ScenarioError> {
        if overrides.is_empty() {
            return Scenario::from_toml_str(text, file);
        }
        let table: Table = text
            .parse()
            .map_err(|e: toml::de::Error| super::validate::syntax_error(file, text, &e))?;
        let mut doc = Value::Table(table);
        let described = apply(&mut doc, file, overrides)?;
        let changed = toml::to_string(&doc).map_err(|e| ScenarioError::Field {
            file: file.into(),
            path: "--set".into(),
            message: e.to_string(),
        })?;
        Scenario::from_toml_str(&changed, &described)
    }

    /// The scenario of an already parsed fixture `doc` (the whole file as a TOML table)
    /// with `overrides` applied in order: the same scenario and the same messages as
    /// [`Scenario::from_toml_str_with`] on the file's text, without parsing the text again.
    /// For studies that build thousands of scenarios from one fixture.
    pub fn from_toml_value_with(
        doc: &Value,
        file: &str,
        overrides: &[Override],
    ) -> Result<Scenario, ScenarioError> {
        let mut doc = doc.clone();
        let described = apply(&mut doc, file, overrides)?;
        let raw: RawScenario = serde_path_to_error::deserialize(doc).map_err(|e| {
            let path = e.path().to_string();
            ScenarioError::Field {
                file: described.clone(),
                path: if path.is_empty() || path == "?" {
                    "(structure)".into()
                } else {
                    path
                },
                message: e.into_inner().message().trim().to_string(),
            }
        })?;
        validate(raw, &described)
    }
}
