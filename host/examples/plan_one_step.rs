//! Builds the default CFM-MPPI* planner (the shipped model, the built-in configuration) for a
//! unicycle and plans one step in a small crowd: what a robot integration does every 0.1 s.
//!
//! ```sh
//! cargo run --release -p flowmppi-host --example plan_one_step
//! ```

use flowmppi_core::{Human, Observation, RobotKind, RobotState, Vec2};
use flowmppi_host::{planner_config::PlannerConfig, planners};

fn main() -> anyhow::Result<()> {
    let kind = RobotKind::Unicycle;
    // `PlannerConfig::from_file("my.toml")` reads a configuration file instead.
    let config = PlannerConfig::builtin();
    let model = planners::load_model(None)?;
    // The robot the configuration describes (its `dynamics` keys over the reference model).
    let robot = config.robot("cfm-mppi-star", kind)?;
    let mut planner = planners::build_with("cfm-mppi-star", robot, 0, Some(model), &config)?;
    // World frame, metres and m/s: the robot at rest at the origin, two people ahead.
    let humans =
        [Human::new(Vec2::new(2.0, 0.3), Vec2::new(-0.8, 0.0)), Human::new(Vec2::new(3.0, -1.0), Vec2::new(0.0, 0.6))];
    let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 0.0), humans: &humans };
    let name = planner.name();
    let plan = planner.plan(&obs)?;
    println!(
        "{name}: execute v = {:.3} m/s, ω = {:.3} rad/s now; planned {} steps, cost {:.3}",
        plan.control.x,
        plan.control.y,
        plan.sequence.len(),
        plan.cost
    );
    Ok(())
}
