//! Shards: which part of a sweep one run does, from `--shard` or a cluster's
//! array variables.

use crate::sweep::SweepError;

/// A part of a sweep: every `count`-th variant starting at `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard index, `< count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Whether variant `id` belongs to this shard.
    pub fn contains(&self, id: usize) -> bool {
        id % self.count == self.index
    }

    /// `K/N`.
    pub fn label(&self) -> String {
        format!("{}/{}", self.index, self.count)
    }

    /// The shard of a run: `--shard K/N`, or `--shard N` with the index from
    /// the environment, or both from the environment: Slurm's
    /// `SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT`,
    /// or Kubernetes' `JOB_COMPLETION_INDEX` of `BRAIDWORM_SHARD_COUNT`.
    /// `None`: the whole sweep (also for `0/1`).
    pub fn resolve(
        arg: Option<&str>,
        env: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<Shard>, SweepError> {
        let usage = |m: String| SweepError::Usage(m);
        let number = |name: &str, text: &str| -> Result<usize, SweepError> {
            text.trim().parse::<usize>().map_err(|_| {
                usage(format!(
                    "{name} = {text:?}: expected a non-negative whole number"
                ))
            })
        };
        let env_index = || -> Result<Option<(usize, &'static str)>, SweepError> {
            if let Some(id) = env("SLURM_ARRAY_TASK_ID") {
                let id = number("SLURM_ARRAY_TASK_ID", &id)?;
                let min = match env("SLURM_ARRAY_TASK_MIN") {
                    Some(m) => number("SLURM_ARRAY_TASK_MIN", &m)?,
                    None => 0,
                };
                let index = id.checked_sub(min).ok_or_else(|| {
                    usage(format!(
                        "SLURM_ARRAY_TASK_ID = {id} is below SLURM_ARRAY_TASK_MIN = {min}"
                    ))
                })?;
                return Ok(Some((index, "SLURM_ARRAY_TASK_ID")));
            }
            if let Some(i) = env("JOB_COMPLETION_INDEX") {
                return Ok(Some((
                    number("JOB_COMPLETION_INDEX", &i)?,
                    "JOB_COMPLETION_INDEX",
                )));
            }
            Ok(None)
        };
        let (index, count, source) = match arg {
            Some(text) => match text.split_once('/') {
                Some((k, n)) => (
                    number("--shard K", k)?,
                    number("--shard N", n)?,
                    "--shard".to_string(),
                ),
                None => {
                    let count = number("--shard N", text)?;
                    let (index, from) = env_index()?.ok_or_else(|| {
                        usage(format!(
                            "--shard {text}: the shard index comes from SLURM_ARRAY_TASK_ID or \
                             JOB_COMPLETION_INDEX, and neither is set; give --shard K/{text}"
                        ))
                    })?;
                    (index, count, from.to_string())
                }
            },
            None => match env_index()? {
                None => return Ok(None),
                Some((index, from)) => {
                    let count_var = if from == "SLURM_ARRAY_TASK_ID" {
                        "SLURM_ARRAY_TASK_COUNT"
                    } else {
                        "BRAIDWORM_SHARD_COUNT"
                    };
                    let count = env(count_var).ok_or_else(|| {
                        usage(format!(
                            "{from} is set but {count_var} is not: set it to the number of \
                             shards, or pass --shard N"
                        ))
                    })?;
                    (index, number(count_var, &count)?, from.to_string())
                }
            },
        };
        if count == 0 || index >= count {
            return Err(usage(format!(
                "shard {index}/{count} (from {source}): need 0 <= K < N, N >= 1 (K is 0-based)"
            )));
        }
        Ok((count > 1).then_some(Shard { index, count }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_from_arguments_and_environment() {
        let none = |_: &str| None;
        assert_eq!(Shard::resolve(None, none).unwrap(), None);
        assert_eq!(
            Shard::resolve(Some("2/5"), none).unwrap(),
            Some(Shard { index: 2, count: 5 })
        );
        assert_eq!(Shard::resolve(Some("0/1"), none).unwrap(), None);
        assert!(Shard::resolve(Some("5/5"), none).is_err());
        assert!(Shard::resolve(Some("1/0"), none).is_err());
        assert!(Shard::resolve(Some("a/2"), none).is_err());
        assert!(Shard::resolve(Some("4"), none).is_err());
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("7".to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some("1".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("10".to_string()),
            _ => None,
        };
        assert_eq!(
            Shard::resolve(None, slurm).unwrap(),
            Some(Shard {
                index: 6,
                count: 10
            })
        );
        let k8s = |k: &str| match k {
            "JOB_COMPLETION_INDEX" => Some("3".to_string()),
            _ => None,
        };
        let e = Shard::resolve(None, k8s).unwrap_err().to_string();
        assert!(e.contains("BRAIDWORM_SHARD_COUNT"), "{e}");
        assert_eq!(
            Shard::resolve(Some("8"), k8s).unwrap(),
            Some(Shard { index: 3, count: 8 })
        );
        let k8s_count = |k: &str| match k {
            "JOB_COMPLETION_INDEX" => Some("3".to_string()),
            "BRAIDWORM_SHARD_COUNT" => Some("4".to_string()),
            _ => None,
        };
        assert_eq!(
            Shard::resolve(None, k8s_count).unwrap(),
            Some(Shard { index: 3, count: 4 })
        );
    }
}
