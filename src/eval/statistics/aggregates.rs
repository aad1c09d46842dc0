//! Aggregates of a score matrix over runs and tasks, each as rliable's `metrics` module
//! computes it (the same formula, the same ties and cut points).

use super::scores::Scores;

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The mean over tasks of each task's mean over runs (rliable `aggregate_mean`):
/// ```text
/// mean = (1/M) Σ_m (1/N_m) Σ_n x_{n,m}
/// ```
/// NaN when a task has no run or there is no task.
pub fn mean_of_task_means(s: &Scores) -> f64 {
    let means: Vec<f64> = s.tasks.iter().map(|t| mean(t)).collect();
    mean(&means)
}

/// The median over tasks of the task means (rliable `aggregate_median`; the midpoint of the
/// two middle values for an even count, as numpy's median).
pub fn median_of_task_means(s: &Scores) -> f64 {
    let mut means: Vec<f64> = s.tasks.iter().map(|t| mean(t)).collect();
    means.sort_by(f64::total_cmp);
    let k = means.len();
    if k == 0 {
        return f64::NAN;
    }
    if k % 2 == 1 {
        means[k / 2]
    } else {
        0.5 * (means[k / 2 - 1] + means[k / 2])
    }
}

/// The interquartile mean of all scores (rliable `aggregate_iqm`, scipy's
/// `trim_mean(scores, 0.25, axis=None)`): with the `K` scores sorted,
/// ```text
/// c = ⌊0.25·K⌋,   IQM = mean(x_(c) … x_(K−c−1))
/// ```
/// the mean of the middle scores after cutting `c` from each end. NaN without scores.
pub fn iqm(s: &Scores) -> f64 {
    let mut all: Vec<f64> = s.all().collect();
    all.sort_by(f64::total_cmp);
    let cut = all.len() / 4;
    mean(&all[cut..all.len() - cut])
}

/// The optimality gap at target `gamma` (rliable `aggregate_optimality_gap`): how far the
/// scores fall short of `gamma` on average, scores above it counting as `gamma`:
/// ```text
/// gap = γ − (1/K) Σ min(x, γ)
/// ```
/// (rliable averages over every score alike, so a task with more runs weighs more.)
pub fn optimality_gap(s: &Scores, gamma: f64) -> f64 {
    let all: Vec<f64> = s.all().map(|x| x.min(gamma)).collect();
    gamma - mean(&all)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(rows: &[&[f64]]) -> Scores {
        Scores::from_runs(&rows.iter().map(|r| r.to_vec()).collect::<Vec<_>>())
    }

    #[test]
    fn the_iqm_cuts_a_quarter_from_each_end() {
        // 8 scores: cut 2 from each end, mean of 3, 4, 5, 6 = 4.5
        let x = s(&[&[1.0, 8.0], &[2.0, 7.0], &[3.0, 6.0], &[100.0, 5.0]]);
        // sorted: 1 2 3 5 6 7 8 100 → middle 3 5 6 7
        assert_eq!(iqm(&x), (3.0 + 5.0 + 6.0 + 7.0) / 4.0);
        // 5 scores: ⌊1.25⌋ = 1 cut from each end
        let y = s(&[&[1.0], &[2.0], &[3.0], &[4.0], &[50.0]]);
        assert_eq!(iqm(&y), 3.0);
        // 3 scores: nothing is cut
        assert_eq!(iqm(&s(&[&[1.0], &[2.0], &[6.0]])), 3.0);
    }

    #[test]
    fn the_mean_averages_task_means_and_the_gap_clips_at_the_target() {
        let x = s(&[&[0.2, 1.0], &[0.4, 0.9]]);
        assert!((mean_of_task_means(&x) - (0.3 + 0.95) / 2.0).abs() < 1e-15);
        assert!((median_of_task_means(&x) - (0.3 + 0.95) / 2.0).abs() < 1e-15);
        // min(x, 0.95): 0.2, 0.95, 0.4, 0.9 → mean 0.6125; gap 0.95 − 0.6125
        assert!((optimality_gap(&x, 0.95) - (0.95 - 0.6125)).abs() < 1e-15);
        assert!(mean_of_task_means(&Scores::default()).is_nan());
    }
}
