//! The probability of improvement of agent X over agent Y (rliable
//! `probability_of_improvement`): on each task, the chance that a run of X scores above a run of
//! Y, ties counting half (the Mann–Whitney U statistic over `n_x·n_y`), averaged over tasks.

use super::scores::Scores;

/// P(X > Y) on one task:
/// ```text
/// P = (1 / (n_x·n_y)) Σ_i Σ_j ( [x_i > y_j] + ½·[x_i = y_j] )
/// ```
/// which is scipy's `mannwhitneyu(x, y, alternative='greater').statistic / (n_x·n_y)`; as
/// rliable does, two identical score lists give exactly ½. NaN when either list is empty.
pub fn task_improvement(x: &[f64], y: &[f64]) -> f64 {
    if x == y {
        return 0.5;
    }
    let mut u = 0.0;
    for &a in x {
        for &b in y {
            if a > b {
                u += 1.0;
            } else if a == b {
                u += 0.5;
            }
        }
    }
    u / (x.len() * y.len()) as f64
}

/// P(X > Y) averaged over the tasks both have (task `m` of `x` against task `m` of `y`).
///
/// # Panics
/// `x` and `y` hold a different number of tasks (a bug in the caller).
pub fn probability_of_improvement(x: &Scores, y: &Scores) -> f64 {
    assert_eq!(
        x.tasks.len(),
        y.tasks.len(),
        "scores of different task sets"
    );
    let per_task: Vec<f64> = x
        .tasks
        .iter()
        .zip(&y.tasks)
        .map(|(a, b)| task_improvement(a, b))
        .collect();
    per_task.iter().sum::<f64>() / per_task.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_count_half_and_identical_runs_are_even() {
        // x = [1, 3], y = [1, 2]: pairs (1,1) ½, (1,2) 0, (3,1) 1, (3,2) 1 → 2.5 / 4
        assert_eq!(task_improvement(&[1.0, 3.0], &[1.0, 2.0]), 0.625);
        assert_eq!(task_improvement(&[0.9, 0.9], &[0.9, 0.9]), 0.5);
        assert_eq!(task_improvement(&[1.0], &[0.0]), 1.0);
        assert_eq!(task_improvement(&[0.0], &[1.0]), 0.0);
        let x = Scores {
            tasks: vec![vec![1.0, 3.0], vec![1.0]],
        };
        let y = Scores {
            tasks: vec![vec![1.0, 2.0], vec![0.0]],
        };
        assert_eq!(probability_of_improvement(&x, &y), (0.625 + 1.0) / 2.0);
    }
}
