//! The core allocates nothing: rewards, gradients, costs, MPPI and `plan()` run under a
//! counting global allocator and must leave the count of this thread at zero.

use flowmppi_core::{
    Human, Observation, Planner, RobotKind, RobotState, Scene, Vec2,
    guidance::reward::{GuidanceParams, GuidanceScene, cbf_reward_grad, goal_reward_grad},
    planner::{MppiPlanner, MppiPlannerConfig},
    refine::cost::CostParams,
    refine::mppi::{ModeSelectiveMppi, MppiParams},
    rng::Gaussian,
};
use nalgebra::Vector2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCS.with(|c| c.get());
    f();
    ALLOCS.with(|c| c.get()) - before
}

fn humans() -> [Human; 30] {
    core::array::from_fn(|i| {
        let a = i as f32 * 0.7;
        Human::new(Vec2::new(3.0 + 2.5 * a.cos(), 3.0 + 2.5 * a.sin()), Vec2::new(-0.5 * a.sin(), 0.5 * a.cos()))
    })
}

#[test]
fn the_counter_sees_allocations() {
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) >= 1);
}

#[test]
fn rewards_gradients_and_costs_do_not_allocate() {
    let hs = humans();
    let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 6.0), humans: &hs };
    let mut u = [Vector2::<f32>::new(0.05, 0.05); 80];
    let mut g = [Vector2::<f32>::zeros(); 80];
    let controls = [Vec2::new(1.0, 0.1); 80];
    let n = allocations_in(|| {
        let scene = Scene::<20>::from_observation(&obs).unwrap();
        let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
        u[3].x = 0.1;
        let a = cbf_reward_grad(&gs, &u, &mut g).unwrap();
        let b = goal_reward_grad(&gs, &u, &mut g).unwrap();
        let c = CostParams::default();
        let m = RobotKind::Unicycle.model();
        let mut pred = flowmppi_core::scene::Prediction::<20, 80>::new();
        pred.update(&scene);
        let scene = pred;
        let d = c.rollout_cost(&m, &scene, &controls, Vec2::zeros())
            + c.selection_score(&m, &scene, &controls, Vec2::zeros(), &controls);
        std::hint::black_box((a, b, d));
    });
    assert_eq!(n, 0);
}

#[test]
fn mppi_and_plan_do_not_allocate() {
    let hs = humans();
    let kind = RobotKind::DoubleIntegrator;
    let mut cfg = MppiPlannerConfig::reference(kind);
    cfg.mppi.samples = 200;
    let mut p = Box::new(MppiPlanner::<20, 80>::new(kind.model(), cfg, 1));
    let mut ms = Box::new(ModeSelectiveMppi::<80, 4>::new());
    let cands = Box::new([[Vec2::new(0.5, 0.5); 80]; 12]);
    let n = allocations_in(|| {
        let mut s = RobotState::AT_REST_ORIGIN;
        for _ in 0..3 {
            let plan = p.plan(&Observation { robot: s, goal: Vec2::new(6.0, 6.0), humans: &hs }).unwrap();
            s = flowmppi_core::RobotModel::step(&kind.model(), &s, plan.control);
        }
        let scene = flowmppi_core::scene::Prediction::<20, 80>::from_scene(p.scene());
        let params = MppiParams { samples: 50, ..MppiParams::default() };
        let r = ms.refine(
            &kind.model(),
            &scene,
            &CostParams::default(),
            &params,
            &mut Gaussian::new(2),
            Vec2::zeros(),
            &[],
            cands.as_flattened(),
            80,
            80,
            4,
        );
        std::hint::black_box(r.unwrap());
    });
    assert_eq!(n, 0);
}

#[test]
fn cfm_planners_do_not_allocate_in_plan() {
    use flowmppi_core::planner::{CfmPlanner, CfmPlannerConfig, Refinement};
    use flowmppi_tests::GaussianField;
    let hs = humans();
    let field = GaussianField { mean: Vec2::new(0.07, 0.07), spread: 0.03, max_len: 80 };
    for r in [Refinement::None, Refinement::Joint, Refinement::ModeSelective] {
        let kind = RobotKind::Unicycle;
        let mut cfg = CfmPlannerConfig::reference(kind, r);
        cfg.mppi.samples = 20;
        let mut p = Box::new(CfmPlanner::<_, 20, 40, 80, 4, 16>::new(field, kind.model(), cfg, 3).unwrap());
        let n = allocations_in(|| {
            let mut s = RobotState::AT_REST_ORIGIN;
            for _ in 0..3 {
                let plan = p.plan(&Observation { robot: s, goal: Vec2::new(6.0, 6.0), humans: &hs }).unwrap();
                s = flowmppi_core::RobotModel::step(&kind.model(), &s, plan.control);
            }
        });
        assert_eq!(n, 0, "{r:?}");
    }
}
