//! A share of a sweep, for running its runs on several machines (a Slurm job
//! array, GNU parallel) and merging the folders afterwards.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A share of a sweep: the runs whose index % `count` == `index` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, 0 ..< count.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether run `index` belongs to this shard.
    pub fn owns(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

/// A `--shard` that is not `I/N` with 0 <= I < N.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("--shard {text:?}: {problem}")]
pub struct ShardError {
    /// The text given.
    pub text: String,
    /// What is wrong with it.
    pub problem: String,
}

impl std::str::FromStr for Shard {
    type Err = ShardError;

    /// `I/N` with 0 <= I < N (0-based, as Slurm's `--array=0-(N-1)` gives
    /// `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`).
    fn from_str(s: &str) -> Result<Shard, ShardError> {
        let err = |problem: String| ShardError {
            text: s.to_string(),
            problem,
        };
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| err("expected I/N, such as 0/4".into()))?;
        let whole = |name: &str, v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|e| err(format!("{name} = {v:?} is not a whole number: {e}")))
        };
        let index = whole("I", i)?;
        let count = whole("N", n)?;
        if count == 0 {
            return Err(err("N must be at least 1".into()));
        }
        if index >= count {
            return Err(err(format!(
                "I is 0-based and must be below N = {count} \
                 (with a 1-based task id, pass $((ID - 1))/{count})"
            )));
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse() {
        assert_eq!(
            "1/4".parse::<Shard>().unwrap(),
            Shard { index: 1, count: 4 }
        );
        assert!("4/4"
            .parse::<Shard>()
            .unwrap_err()
            .to_string()
            .contains("0-based"));
        assert!("1".parse::<Shard>().is_err());
        assert!("0/0".parse::<Shard>().is_err());
    }
}
