//! A step's actions for several robots, checked before anything moves.

use crate::env::error::EnvError;

/// Orders `actions` (robot index, action) by robot, checking that they name each robot still
/// in the episode (`live[k]`) exactly once. Returns one action per robot, `None` for those
/// that have finished.
///
/// # Errors
/// [`EnvError::BadRobotAction`] naming the first robot that is missing, finished, unknown or
/// given twice.
pub fn check_robot_actions(
    live: &[bool],
    actions: &[(usize, [f32; 5])],
) -> Result<Vec<Option<[f32; 5]>>, EnvError> {
    let last = live.len().saturating_sub(1);
    let bad = |robot, problem| EnvError::BadRobotAction {
        robot,
        problem,
        last,
    };
    let mut out: Vec<Option<[f32; 5]>> = vec![None; live.len()];
    for &(robot, action) in actions {
        match live.get(robot) {
            None => return Err(bad(robot, "an action for the unknown")),
            Some(false) => return Err(bad(robot, "an action for the finished")),
            Some(true) if out[robot].is_some() => return Err(bad(robot, "two actions for")),
            Some(true) => out[robot] = Some(action),
        }
    }
    if let Some(robot) = (0..live.len()).find(|&k| live[k] && out[k].is_none()) {
        return Err(bad(robot, "no action for"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_live_robot_needs_exactly_one_action() {
        let live = [true, false, true];
        let a = [0.5; 5];
        let ok = check_robot_actions(&live, &[(2, a), (0, [0.0; 5])]).expect("valid");
        assert_eq!(ok, vec![Some([0.0; 5]), None, Some(a)]);
        let msg = |acts: &[(usize, [f32; 5])]| {
            check_robot_actions(&live, acts)
                .expect_err("invalid")
                .to_string()
        };
        assert!(msg(&[(0, a)]).starts_with("no action for robot_2;"));
        assert!(msg(&[(0, a), (2, a), (1, a)]).starts_with("an action for the finished robot_1;"));
        assert!(msg(&[(0, a), (2, a), (3, a)]).starts_with("an action for the unknown robot_3;"));
        assert!(msg(&[(0, a), (0, a), (2, a)]).starts_with("two actions for robot_0;"));
    }
}
