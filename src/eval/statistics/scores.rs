//! A score matrix: `runs × tasks`, each task (column) with its own number of runs, as rliable's
//! `(num_runs, num_tasks)` arrays (which need equal counts; throng allows a task fewer runs).

/// Scores per task: `tasks[m]` holds the runs' scores on task `m`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scores {
    /// One vector of run scores per task.
    pub tasks: Vec<Vec<f64>>,
}

impl Scores {
    /// Scores from rows of runs (`rows[n][m]`: run `n` on task `m`), rliable's layout.
    ///
    /// # Panics
    /// Rows of different lengths (a bug in the caller).
    pub fn from_runs(rows: &[Vec<f64>]) -> Self {
        let m = rows.first().map_or(0, Vec::len);
        assert!(
            rows.iter().all(|r| r.len() == m),
            "rows of different lengths"
        );
        Self {
            tasks: (0..m)
                .map(|t| rows.iter().map(|r| r[t]).collect())
                .collect(),
        }
    }

    /// Every score, task after task.
    pub fn all(&self) -> impl Iterator<Item = f64> + '_ {
        self.tasks.iter().flatten().copied()
    }

    /// Whether there is no score at all.
    pub fn is_empty(&self) -> bool {
        self.tasks.iter().all(Vec::is_empty)
    }
}
