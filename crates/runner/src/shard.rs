//! Shards: a study's chunks dealt round-robin to `N` processes (`slosh run --shard K/N`), so
//! that a cluster job array splits one study without coordination.

/// `K/N`: this process runs the `K`-th of `N` interleaved shares of the chunks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard index.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Whether chunk `c` belongs to this shard (chunks are dealt round-robin).
    pub fn owns(&self, chunk: u64) -> bool {
        chunk % self.count == self.index - 1
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard {s}: expected K/N with 1 <= K <= N, e.g. 2/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k >= 1 && n >= 1 && k <= n {
            Ok(Shard { index: k, count: n })
        } else {
            Err(bad())
        }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Name of the folder under the results directory that holds the scripts and job logs.
pub const SLURM_SUBDIR: &str = "slurm";
