//! A recorded social-force episode renders to an SVG with every piece; the recording holds
//! the robot and the humans at the same instants and the plans at the requested steps.

use flowmppi_core::{HORIZON, RobotKind};
use flowmppi_host::env::{Environment, SfmParams, SocialForceEnv};
use flowmppi_host::eval::baseline::StraightToGoal;
use flowmppi_host::eval::runner::{EpisodeConfig, Record, run_episode};
use flowmppi_host::plot::episode::{PlotOptions, render_svg};

#[test]
fn sfm_episode_renders() {
    let kind = RobotKind::Unicycle;
    let mut env = SocialForceEnv::new(SfmParams::default(), 3).unwrap();
    let mut p = StraightToGoal::new(kind.model(), 1.0, HORIZON);
    let cfg = EpisodeConfig { record: Record { trajectory: true, plan_steps: vec![0, 20, 40] }, ..Default::default() };
    let ep = run_episode(3, &mut env, kind.model(), &mut p, &cfg, None);
    let t = ep.trajectory.unwrap();
    assert_eq!(t.robot.len(), HORIZON + 1);
    assert_eq!(t.humans.len(), HORIZON + 1);
    assert_eq!(t.humans.last().unwrap().as_slice(), env.humans());
    assert_eq!(t.snapshots.iter().map(|s| s.step).collect::<Vec<_>>(), vec![0, 20, 40]);
    for s in &t.snapshots {
        assert_eq!(s.state, t.robot[s.step]);
        assert_eq!(s.path.len(), s.controls.len() + 1);
        // The first planned control is the one executed.
        assert_eq!(s.controls[0], t.controls[s.step]);
    }
    let svg =
        render_svg(&t, &PlotOptions { title: "sfm / unicycle / straight — scenario 3".into(), ..Default::default() });
    assert_eq!(svg.matches("<polyline").count(), 20 + 3 + 1, "20 humans, 3 plans, 1 robot");
    assert!(svg.contains("t=40"));
    if let Ok(dir) = std::env::var("FLOWMPPI_PLOT_DIR") {
        std::fs::write(std::path::Path::new(&dir).join("eval_plot_sfm3.svg"), &svg).unwrap();
    }
}
