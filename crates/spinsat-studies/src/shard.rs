//! Which part of a Monte Carlo study this process runs: `--shard I/K`, or the index an
//! array job's engine gives its task — Slurm (`SLURM_ARRAY_TASK_ID`, counted from
//! `SLURM_ARRAY_TASK_MIN`, with `SLURM_ARRAY_TASK_COUNT`), Kubernetes Indexed Jobs
//! (`JOB_COMPLETION_INDEX`, the count from `--shards`), AWS Batch array jobs
//! (`AWS_BATCH_JOB_ARRAY_INDEX`, with `AWS_BATCH_JOB_ARRAY_SIZE` or `--shards`). Shard I of
//! K runs the contiguous runs ⌊I·N/K⌋ … ⌊(I+1)·N/K⌋ − 1.

/// Shard `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index.
    pub index: u64,
    /// Number of shards, ≥ 1.
    pub count: u64,
}

/// A shard that cannot be worked out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{source_name}: {message}")]
pub struct ShardError {
    /// Where the shard came from (`--shard`, `SLURM_ARRAY_TASK_ID`, …).
    pub source_name: String,
    /// What is wrong.
    pub message: String,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: u64, count: u64, source_name: &str) -> Result<Shard, ShardError> {
        if count == 0 || index >= count {
            return Err(ShardError {
                source_name: source_name.into(),
                message: format!(
                    "shard {index} of {count}: the index must be below the count (0 ≤ I < K)"
                ),
            });
        }
        Ok(Shard { index, count })
    }

    /// Parse `I/K`.
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let err = |message: String| ShardError {
            source_name: "--shard".into(),
            message,
        };
        let (i, k) = text.split_once('/').ok_or_else(|| {
            err(format!(
                "`{text}` is not I/K (e.g. 2/8: the third of eight)"
            ))
        })?;
        let i = i
            .trim()
            .parse()
            .map_err(|_| err(format!("`{i}` is not a shard index")))?;
        let k = k
            .trim()
            .parse()
            .map_err(|_| err(format!("`{k}` is not a shard count")))?;
        Shard::new(i, k, "--shard")
    }

    /// The runs of this shard of a study of `runs`: [lo, hi).
    pub fn range(&self, runs: u64) -> (u64, u64) {
        let at = |i: u64| ((i as u128 * runs as u128) / self.count as u128) as u64;
        (at(self.index), at(self.index + 1))
    }

    /// The shard from `--shard` (`flag`), else from the array job's environment (`env`
    /// looks a variable up; `shards` is `--shards K`), else the whole study. Returns where
    /// it came from, for the log.
    pub fn resolve(
        flag: Option<&str>,
        shards: Option<u64>,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<(Shard, String), ShardError> {
        if let Some(t) = flag {
            return Ok((Shard::parse(t)?, "--shard".into()));
        }
        let num = |name: &str| -> Result<Option<u64>, ShardError> {
            match env(name) {
                None => Ok(None),
                Some(v) if v.trim().is_empty() => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| ShardError {
                    source_name: name.into(),
                    message: format!("`{v}` is not a whole number"),
                }),
            }
        };
        let count = |name: &str, var: Option<&str>| -> Result<u64, ShardError> {
            if let Some(v) = var
                && let Some(k) = num(v)?
            {
                return Ok(k);
            }
            shards.ok_or_else(|| ShardError {
                source_name: name.into(),
                message: match var {
                    Some(v) => format!("set, but neither {v} nor --shards gives the number of shards"),
                    None => "set, but --shards does not give the number of shards (the Job's completions)".into(),
                },
            })
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let k = count("SLURM_ARRAY_TASK_ID", Some("SLURM_ARRAY_TASK_COUNT"))?;
            let i = id.checked_sub(min).ok_or_else(|| ShardError {
                source_name: "SLURM_ARRAY_TASK_ID".into(),
                message: format!("{id} is below SLURM_ARRAY_TASK_MIN = {min}"),
            })?;
            return Ok((
                Shard::new(i, k, "SLURM_ARRAY_TASK_ID")?,
                format!("Slurm array task {id} (of {k}, from {min})"),
            ));
        }
        if let Some(i) = num("JOB_COMPLETION_INDEX")? {
            let k = count("JOB_COMPLETION_INDEX", None)?;
            return Ok((
                Shard::new(i, k, "JOB_COMPLETION_INDEX")?,
                format!("Kubernetes completion index {i} (of {k})"),
            ));
        }
        if let Some(i) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
            let k = count(
                "AWS_BATCH_JOB_ARRAY_INDEX",
                Some("AWS_BATCH_JOB_ARRAY_SIZE"),
            )?;
            return Ok((
                Shard::new(i, k, "AWS_BATCH_JOB_ARRAY_INDEX")?,
                format!("AWS Batch array index {i} (of {k})"),
            ));
        }
        match shards {
            Some(k) if k != 1 => Err(ShardError {
                source_name: "--shards".into(),
                message: format!(
                    "{k} shards, but no shard index: give --shard I/{k}, or run inside an array job"
                ),
            }),
            _ => Ok((Shard::ALL, "the whole study".into())),
        }
    }

    /// The shard file's name: `shard-IIIII-of-KKKKK.parquet`.
    pub fn file_name(&self) -> String {
        format!("shard-{:05}-of-{:05}.parquet", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(vars: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let v: Vec<(String, String)> = vars
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        move |k| v.iter().find(|(a, _)| a == k).map(|(_, b)| b.clone())
    }

    #[test]
    fn shards_cover_every_run_once() {
        for (n, k) in [(10, 4), (3, 5), (1109, 7), (0, 2)] {
            let mut next = 0;
            for i in 0..k {
                let (lo, hi) = Shard { index: i, count: k }.range(n);
                assert_eq!(lo, next);
                next = hi;
            }
            assert_eq!(next, n);
        }
    }

    #[test]
    fn the_shard_comes_from_the_flag_or_the_array_job() {
        let none = env(&[]);
        assert_eq!(
            Shard::resolve(Some("2/8"), None, &none).unwrap().0,
            Shard { index: 2, count: 8 }
        );
        assert_eq!(Shard::resolve(None, None, &none).unwrap().0, Shard::ALL);
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(
            Shard::resolve(None, None, &slurm).unwrap().0,
            Shard { index: 1, count: 4 }
        );
        // The flag wins over the environment.
        assert_eq!(
            Shard::resolve(Some("0/1"), None, &slurm).unwrap().0,
            Shard::ALL
        );
        let k8s = env(&[("JOB_COMPLETION_INDEX", "3")]);
        assert_eq!(
            Shard::resolve(None, Some(10), &k8s).unwrap().0,
            Shard {
                index: 3,
                count: 10
            }
        );
        let e = Shard::resolve(None, None, &k8s).unwrap_err().to_string();
        assert!(
            e.contains("JOB_COMPLETION_INDEX") && e.contains("--shards"),
            "{e}"
        );
        let aws = env(&[
            ("AWS_BATCH_JOB_ARRAY_INDEX", "0"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "2"),
        ]);
        assert_eq!(
            Shard::resolve(None, None, &aws).unwrap().0,
            Shard { index: 0, count: 2 }
        );
    }

    #[test]
    fn bad_shards_are_refused_by_their_source() {
        for (t, needle) in [
            ("4/4", "below the count"),
            ("x/4", "not a shard index"),
            ("3", "not I/K"),
        ] {
            let e = Shard::parse(t).unwrap_err().to_string();
            assert!(e.starts_with("--shard:") && e.contains(needle), "{t}: {e}");
        }
        let bad = env(&[
            ("SLURM_ARRAY_TASK_ID", "x"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        let e = Shard::resolve(None, None, &bad).unwrap_err().to_string();
        assert!(e.starts_with("SLURM_ARRAY_TASK_ID: `x`"), "{e}");
        let e = Shard::resolve(None, Some(4), &env(&[]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("no shard index"), "{e}");
    }
}
