//! Which frames of a job this process renders: frame `k` belongs to shard `k mod N`. The shard
//! comes from `--shard I/N`, else from the batch system that started the process — a Slurm job
//! array or a Kubernetes Indexed Job — else it is the whole job.

use std::fmt;

/// Shard `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based, `< count`: this shard renders frames `k` with `k mod count == index`.
    pub index: usize,
    /// How many shards the job is split into, at least 1.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Shard::ALL
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The whole job.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, ShardError> {
        if count == 0 {
            return Err(ShardError::NoShards);
        }
        if index >= count {
            return Err(ShardError::OutOfRange { index, count });
        }
        Ok(Shard { index, count })
    }

    /// Parses `I/N`.
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let not_i_n = || ShardError::NotIndexOfCount { text: text.to_string() };
        let (i, n) = text.split_once('/').ok_or_else(not_i_n)?;
        let number = |s: &str| s.trim().parse::<usize>().map_err(|_| not_i_n());
        Shard::new(number(i)?, number(n)?)
    }

    /// Whether frame `frame` is this shard's.
    pub fn owns(&self, frame: usize) -> bool {
        frame % self.count == self.index
    }

    /// Whether this is the whole job.
    pub fn is_all(&self) -> bool {
        self.count == 1
    }

    /// The shard a batch system gave this process, read through `var` (the environment): a
    /// Slurm array task (`SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN` of
    /// `SLURM_ARRAY_TASK_COUNT`; the array must be dense, with no step), else a Kubernetes
    /// Indexed Job pod (`JOB_COMPLETION_INDEX` of `VKSHADE_SHARDS`, which the manifest must
    /// set: Kubernetes does not pass the completion count). `None` when neither is there. The
    /// error names the variable.
    pub fn from_env(
        var: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<(Shard, &'static str)>, ShardError> {
        let number = |name: &'static str| -> Result<Option<usize>, ShardError> {
            match var(name).filter(|v| !v.is_empty()) {
                None => Ok(None),
                Some(value) => {
                    value.trim().parse().map(Some).map_err(|_| ShardError::NotANumber { name, value })
                }
            }
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let need = |name: &'static str| number(name)?.ok_or(ShardError::SlurmUnset { name });
            let (min, max, count) = (
                need("SLURM_ARRAY_TASK_MIN")?,
                need("SLURM_ARRAY_TASK_MAX")?,
                need("SLURM_ARRAY_TASK_COUNT")?,
            );
            let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
            if step != 1 || max < min || max - min + 1 != count {
                return Err(ShardError::SparseArray { min, max, count, step });
            }
            let index = id.checked_sub(min).ok_or(ShardError::BelowMin)?;
            let shard = Shard::new(index, count).map_err(|e| e.in_variable("SLURM_ARRAY_TASK_ID"))?;
            return Ok(Some((shard, "Slurm array")));
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = number("VKSHADE_SHARDS")?.ok_or(ShardError::NoShardCount)?;
            let shard = Shard::new(index, count).map_err(|e| e.in_variable("JOB_COMPLETION_INDEX"))?;
            return Ok(Some((shard, "Kubernetes Indexed Job")));
        }
        Ok(None)
    }

    /// `path` with this shard in its name: `manifest.jsonl` → `manifest.shard-1-of-4.jsonl`
    /// (the whole job's is `path` itself).
    pub fn file_name(&self, path: &std::path::Path) -> std::path::PathBuf {
        if self.is_all() {
            return path.to_path_buf();
        }
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let name = match path.extension() {
            Some(ext) => format!("{stem}.shard-{}-of-{}.{}", self.index, self.count, ext.to_string_lossy()),
            None => format!("{stem}.shard-{}-of-{}", self.index, self.count),
        };
        path.with_file_name(name)
    }
}

/// What is wrong with a shard, as given or as a batch system's environment describes it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// A count of zero shards.
    #[error("the shard count must be at least 1")]
    NoShards,
    /// An index not below the count.
    #[error("shard index {index} is out of range: shards are 0 to {} of {count}", count - 1)]
    OutOfRange {
        /// The index given.
        index: usize,
        /// The count given (at least 1).
        count: usize,
    },
    /// Text that is not `I/N`.
    #[error("`{text}` is not I/N (e.g. 0/4)")]
    NotIndexOfCount {
        /// The text as given.
        text: String,
    },
    /// An environment variable that is not a whole number.
    #[error("{name}={value} is not a whole number")]
    NotANumber {
        /// The variable.
        name: &'static str,
        /// Its value.
        value: String,
    },
    /// A Slurm array variable missing beside `SLURM_ARRAY_TASK_ID`.
    #[error("{name} is not set, but SLURM_ARRAY_TASK_ID is")]
    SlurmUnset {
        /// The missing variable.
        name: &'static str,
    },
    /// A Slurm array with a step or gaps.
    #[error(
        "the Slurm array {min}-{max} has {count} task(s) with step {step}: vkshade shards a job as \
         frame k -> task k mod N, which needs a dense array such as --array=0-{}",
        count.max(&1) - 1
    )]
    SparseArray {
        /// `SLURM_ARRAY_TASK_MIN`.
        min: usize,
        /// `SLURM_ARRAY_TASK_MAX`.
        max: usize,
        /// `SLURM_ARRAY_TASK_COUNT`.
        count: usize,
        /// `SLURM_ARRAY_TASK_STEP`.
        step: usize,
    },
    /// A Slurm task below the array's first.
    #[error("SLURM_ARRAY_TASK_ID is below SLURM_ARRAY_TASK_MIN")]
    BelowMin,
    /// A Kubernetes Indexed Job without `VKSHADE_SHARDS`.
    #[error(
        "JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job) but VKSHADE_SHARDS is not: \
         set it to the Job's completions in the pod's env"
    )]
    NoShardCount,
    /// A shard out of range, as an environment variable gave it.
    #[error("{variable}: {source}")]
    Variable {
        /// The variable that gave the index.
        variable: &'static str,
        /// What is wrong.
        source: Box<ShardError>,
    },
}

impl ShardError {
    fn in_variable(self, variable: &'static str) -> ShardError {
        ShardError::Variable { variable, source: Box::new(self) }
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;
    use std::path::Path;

    use super::*;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: HashMap<String, String> =
            pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        move |k| map.get(k).cloned()
    }

    #[test]
    fn parses_and_owns_frames_modulo_the_count() {
        let s = Shard::parse("1/3").unwrap();
        assert_eq!((0..7).filter(|&k| s.owns(k)).collect::<Vec<_>>(), [1, 4]);
        assert!(Shard::parse("3/3").unwrap_err().to_string().contains("out of range"));
        assert!(Shard::parse("0/0").is_err());
        assert!(Shard::parse("1-3").is_err());
        assert_eq!(Shard::ALL.file_name(Path::new("out/m.jsonl")), Path::new("out/m.jsonl"));
        assert_eq!(s.file_name(Path::new("out/m.jsonl")), Path::new("out/m.shard-1-of-3.jsonl"));
    }

    #[test]
    fn reads_slurm_arrays_and_refuses_steps_and_gaps() {
        let slurm = |id, min, max, count, step: Option<&str>| {
            let mut v = vec![
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", min),
                ("SLURM_ARRAY_TASK_MAX", max),
                ("SLURM_ARRAY_TASK_COUNT", count),
            ];
            if let Some(s) = step {
                v.push(("SLURM_ARRAY_TASK_STEP", s));
            }
            Shard::from_env(env(&v))
        };
        assert_eq!(
            slurm("5", "3", "6", "4", None).unwrap(),
            Some((Shard { index: 2, count: 4 }, "Slurm array"))
        );
        assert_eq!(slurm("0", "0", "3", "4", Some("1")).unwrap().unwrap().0, Shard { index: 0, count: 4 });
        assert!(
            slurm("2", "0", "8", "5", Some("2")).unwrap_err().to_string().contains("dense array"),
            "--array=0-9:2"
        );
        assert!(
            slurm("3", "1", "5", "3", None).unwrap_err().to_string().contains("dense array"),
            "--array=1,3,5"
        );
        assert!(slurm("x", "0", "1", "2", None).unwrap_err().to_string().contains("SLURM_ARRAY_TASK_ID=x"));
    }

    #[test]
    fn reads_kubernetes_indexed_jobs_with_the_count_from_vkshade_shards() {
        let k8s = Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "2"), ("VKSHADE_SHARDS", "8")])).unwrap();
        assert_eq!(k8s, Some((Shard { index: 2, count: 8 }, "Kubernetes Indexed Job")));
        assert!(
            Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "2")]))
                .unwrap_err()
                .to_string()
                .contains("VKSHADE_SHARDS")
        );
        let over = Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "8"), ("VKSHADE_SHARDS", "8")]));
        assert!(over.unwrap_err().to_string().contains("out of range"));
        assert_eq!(Shard::from_env(env(&[])).unwrap(), None);
    }
}
