//! The candidates of a CFM planner that are not guided samples: the previous plan kept
//! ([`CfmPlannerConfig::keep_previous_plan`]), a braking plan
//! ([`CfmPlannerConfig::keep_braking_plan`]) and a goal plan
//! ([`CfmPlannerConfig::goal_plan_speed`]), each written into a guided candidate's place
//! before costing and selection.

#[cfg(doc)]
use super::CfmPlannerConfig;
use super::{CfmPlanner, StepShape};
use crate::{DT, Error, Robot, RobotModel, RobotState, Vec2, prior::VelocityField};

impl<V: VelocityField, const N: usize, const S: usize, const H: usize, const KS: usize, const W: usize>
    CfmPlanner<V, N, S, H, KS, W>
{
    /// Stage 3's last part, [`CfmPlannerConfig::keep_previous_plan`]: the previous plan's
    /// controls shifted one step into the last candidate's place (its key point rolled out
    /// from `state` with `diverse`). Returns whether it did: only when on and there is a
    /// previous plan.
    #[inline(always)]
    pub(super) fn keep_previous(&mut self, shape: &StepShape, state: &RobotState, diverse: bool) -> bool {
        if !self.cfg.keep_previous_plan || self.prev_opt_len == 0 {
            return false;
        }
        let StepShape { h, hs, .. } = *shape;
        let last = self.prev_opt_len - 1;
        let kept = &mut self.controls[S - 1];
        for (k, u) in kept[..h].iter_mut().enumerate() {
            *u = self.prev_opt[(k + 1).min(last)];
        }
        if diverse {
            self.keys[S - 1] = key_point(&self.robot, state, &kept[..self.cfg.diversity_steps.min(hs)]);
        }
        true
    }

    /// Stage 3's very last part, [`CfmPlannerConfig::keep_braking_plan`]: the braking plan,
    /// rolled out from `state`, into its candidate's place (its key point too with
    /// `diverse`). Returns that place: none when off, or when the kept plan holds the only one.
    #[inline(always)]
    pub(super) fn keep_braking(&mut self, shape: &StepShape, state: &RobotState, diverse: bool) -> Option<usize> {
        if !self.cfg.keep_braking_plan {
            return None;
        }
        let slot = S.checked_sub(1 + usize::from(self.cfg.keep_previous_plan))?;
        let StepShape { h, hs, .. } = *shape;
        let braking = &mut self.controls[slot];
        let mut s = *state;
        for u in braking[..h].iter_mut() {
            *u = self.robot.brake(&s);
            s = self.robot.step(&s, *u);
        }
        if diverse {
            self.keys[slot] = key_point(&self.robot, state, &braking[..self.cfg.diversity_steps.min(hs)]);
        }
        Some(slot)
    }

    /// Stage 3's goal part, [`CfmPlannerConfig::goal_plan_speed`]: the goal plan, tracked
    /// from `state`, into its candidate's place (its key point too with `diverse`). Returns
    /// that place: none when off, or when the kept and braking plans hold every place.
    #[inline(always)]
    pub(super) fn keep_goal(
        &mut self,
        shape: &StepShape,
        state: &RobotState,
        diverse: bool,
    ) -> Result<Option<usize>, Error> {
        let speed = self.cfg.goal_plan_speed;
        if speed <= 0.0 {
            return Ok(None);
        }
        let taken = 1 + usize::from(self.cfg.keep_previous_plan) + usize::from(self.cfg.keep_braking_plan);
        let Some(slot) = S.checked_sub(taken) else {
            return Ok(None);
        };
        let StepShape { h, hs, .. } = *shape;
        let goal = self.scene.goal();
        let mut p = self.robot.tracked_point(state);
        let stride = speed * DT;
        for v in self.tmp[..h].iter_mut() {
            let r = goal - p;
            let d = crate::math::lanes::norm(r);
            // Full speed, then the last bit exactly onto the goal, then still.
            *v = if d > stride { r * (speed / d) } else { r / DT };
            p += *v * DT;
        }
        self.robot.track(state, &self.tmp[..h], &mut self.controls[slot][..h])?;
        if diverse {
            self.keys[slot] = key_point(&self.robot, state, &self.controls[slot][..self.cfg.diversity_steps.min(hs)]);
        }
        Ok(Some(slot))
    }
}

/// A candidate's diversity key from its controls: where they move `robot`'s tracked point
/// from `state` (metres, world frame), for the candidates that are not guided samples.
#[inline(always)]
fn key_point(robot: &Robot, state: &RobotState, controls: &[Vec2]) -> Vec2 {
    let mut s = *state;
    for u in controls {
        s = robot.step(&s, *u);
    }
    robot.tracked_point(&s) - robot.tracked_point(state)
}

/// The world-frame velocities (m/s) of `robot`'s tracked point under `controls` from
/// `state`, one per control, into `out` (as long as `controls`).
#[inline(always)]
pub(super) fn tracked_velocities(robot: &Robot, state: &RobotState, controls: &[Vec2], out: &mut [Vec2]) {
    let mut s = *state;
    let mut p = robot.tracked_point(&s);
    for (u, v) in controls.iter().zip(out.iter_mut()) {
        s = robot.step(&s, *u);
        let q = robot.tracked_point(&s);
        *v = (q - p) / DT;
        p = q;
    }
}
