use super::*;
use flowmppi_core::{planner::FrameAxis, planner::WarmSource, refine::mppi::HorizonMode};

const KINDS: [RobotKind; 3] = [RobotKind::Unicycle, RobotKind::DoubleIntegrator, RobotKind::SingleIntegrator];

fn err(r: Result<impl std::fmt::Debug>) -> String {
    format!("{:#}", r.expect_err("expected an error"))
}

#[test]
fn reference_file_is_the_cores_reference_for_every_robot_and_planner() {
    let empty = PlannerConfig::parse("empty", "").unwrap();
    for kind in KINDS {
        for name in planners::NAMES {
            for c in [PlannerConfig::reference(), empty.clone()] {
                let s = c.settings(name, kind).unwrap();
                let want = if planners::is_diffusion(name) {
                    CfmPlannerConfig::reference_diffusion
                } else {
                    CfmPlannerConfig::reference
                };
                for r in [Refinement::None, Refinement::Joint, Refinement::ModeSelective] {
                    assert_eq!(s.cfm(r), want(kind, r), "{name} {kind:?}");
                }
                assert_eq!(s.mppi_planner(), MppiPlannerConfig::reference(kind), "{name} {kind:?}");
            }
        }
    }
}

type CfmOf = fn(RobotKind, Refinement) -> CfmPlannerConfig;

/// Checks that `c` resolves, for every robot, to `mppi(kind)` for plain MPPI, to
/// `cfm(kind, r)` for every CFM planner with its refinement `r`, and to `diff(kind, r)` for
/// the diffusion baselines, at size `size`.
fn assert_resolves_to(
    c: &PlannerConfig,
    size: SizeKey,
    cfm: CfmOf,
    diff: CfmOf,
    mppi: fn(RobotKind) -> MppiPlannerConfig,
) {
    for kind in KINDS {
        for name in planners::NAMES {
            let s = c.settings(name, kind).unwrap();
            assert_eq!(s.size, size, "{name} {kind:?}");
            if *name == "mppi" {
                assert_eq!(s.mppi_planner(), mppi(kind), "{kind:?}");
                continue;
            }
            let want = if planners::is_diffusion(name) { diff } else { cfm };
            let r = planners::refinement_of(name).unwrap();
            assert_eq!(s.cfm(r), want(kind, r), "{name} {kind:?}");
        }
    }
}

#[test]
fn default_file_is_the_cores_tuned_configuration_for_every_robot_and_planner() {
    assert_resolves_to(
        &PlannerConfig::builtin(),
        SizeKey::Paper,
        CfmPlannerConfig::tuned,
        CfmPlannerConfig::tuned_diffusion,
        MppiPlannerConfig::tuned,
    );
}

#[test]
fn mcu_file_is_the_cores_microcontroller_configuration() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/mcu.toml");
    let c = PlannerConfig::from_file(&path).unwrap();
    assert_resolves_to(
        &c,
        SizeKey::Mcu,
        CfmPlannerConfig::mcu,
        CfmPlannerConfig::mcu_diffusion,
        MppiPlannerConfig::mcu,
    );
}

#[test]
fn a_file_can_extend_the_default_and_name_the_mcu_size() {
    let c = PlannerConfig::parse("x", "extends = \"default\"\nsize = \"mcu\"\n[refine]\nmodes = 4\n").unwrap();
    let s = c.settings("cfm-mppi-star", RobotKind::Unicycle).unwrap();
    let d = PlannerConfig::builtin().settings("cfm-mppi-star", RobotKind::Unicycle).unwrap();
    assert_eq!(s.size, SizeKey::Mcu);
    assert_eq!((s.sampler.clone(), s.cost, s.arrival_speed), (d.sampler.clone(), d.cost, d.arrival_speed));
    assert_eq!(s.modes, 4);
    // The label hashes the default's text too, so a changed default is a changed config.
    assert_ne!(c.label().sha256, PlannerConfig::parse("x", "size = \"mcu\"").unwrap().label().sha256);
    // More modes than the microcontroller planner holds, extends below the top, in --set.
    let five = PlannerConfig::parse("x", "size = \"mcu\"\n[refine]\nmodes = 5\n").unwrap();
    assert!(err(five.settings("cfm-mppi-star", RobotKind::Unicycle)).contains("refine.modes: at most 4"));
    assert!(err(PlannerConfig::parse("x", "[planner.mppi]\nextends = \"default\"\n")).contains("extends"));
    assert!(err(PlannerConfig::builtin().with_set("extends=default")).contains("extends"));
    assert!(err(PlannerConfig::parse("x", "extends = \"mine.toml\"")).contains("extends"));
    // Only an "mcu" size shows in the resolved text.
    assert!(!PlannerConfig::builtin().resolved_toml("mppi", RobotKind::Unicycle).unwrap().contains("size"));
    assert!(c.resolved_toml("mppi", RobotKind::Unicycle).unwrap().contains("size = \"mcu\""));
}

#[test]
fn default_file_parses_and_resolves_for_every_robot_and_planner() {
    for kind in KINDS {
        for name in planners::NAMES {
            PlannerConfig::builtin().settings(name, kind).unwrap();
        }
    }
    assert_eq!(PlannerConfig::builtin().label().name, "default");
    assert_eq!(PlannerConfig::builtin().label().sha256, sha256_16(DEFAULT_TOML.as_bytes()));
}

#[test]
fn shipped_configs_all_parse() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let c = PlannerConfig::from_file(&p).unwrap();
            for kind in KINDS {
                for name in planners::NAMES {
                    c.settings(name, kind).unwrap_or_else(|e| panic!("{}: {e:#}", p.display()));
                }
            }
            n += 1;
        }
    }
    assert!(n >= 2, "configs/ holds default.toml and reference.toml at least");
}

#[test]
fn unknown_keys_and_wrong_types_are_named_with_their_line() {
    let e = err(PlannerConfig::parse("x.toml", "[sampler]\nw_safee = [1.0]\n"));
    assert!(e.contains("x.toml") && e.contains("w_safee") && e.contains("line 2"), "{e}");
    let e = err(PlannerConfig::parse("x.toml", "[cost]\ngoal_weight = \"high\"\n"));
    assert!(e.contains("line 2") && e.contains("goal_weight") || e.contains("invalid type"), "{e}");
    let e = err(PlannerConfig::parse("x.toml", "frame = \"sideways\"\n"));
    assert!(e.contains("sideways"), "{e}");
    let e = err(PlannerConfig::parse("x.toml", "[robot.tricycle.cost]\ngoal_weight = 1.0\n"));
    assert!(e.contains("robot.tricycle") && e.contains("unknown robot"), "{e}");
    let e = err(PlannerConfig::parse("x.toml", "[planner.rrt.cost]\ngoal_weight = 1.0\n"));
    assert!(e.contains("planner.rrt") && e.contains("unknown planner"), "{e}");
    let e = err(PlannerConfig::parse("x.toml", "[robot.unicycle.planner.mppi.cost]\ngoal_weight = 1.0\n"));
    assert!(e.contains("robot.unicycle.planner") && e.contains("cannot nest"), "{e}");
    let e = err(PlannerConfig::parse("x.toml", "[sampler]\nw_safe = [1,2,3,4,5,6,7,8,9]\n")
        .and_then(|c| c.settings("cfm", RobotKind::Unicycle)));
    assert!(e.contains("sampler.w_safe") && e.contains("at most 8"), "{e}");
}

#[test]
fn invalid_values_name_the_key_and_its_invariant() {
    let cases = [
        ("[sampler]\ncold_schedule = [0.0, 0.5, 0.4, 1.0]", "sampler.cold_schedule"),
        ("[sampler]\nwarm_schedule = [0.8, 0.9]", "sampler.warm_schedule"),
        ("[sampler]\nw_safe = []", "sampler.w_safe"),
        ("[sampler]\nmarkup = 0.0", "sampler.markup"),
        ("[sampler]\nhistory = 17", "sampler.history"),
        ("[guidance]\nscale = -1.0", "guidance.scale"),
        ("[guidance]\nradius_m = -0.1", "guidance.radius_m"),
        ("[refine]\nlambda = 0.0", "refine.lambda"),
        ("[refine]\nsamples = 0", "refine.samples"),
        ("[refine]\nsigma = [-1.0, 0.3]", "refine.sigma"),
        ("[refine]\nmodes = 0", "refine.modes"),
        ("[refine]\nmodes = 11", "refine.modes"),
        ("[mppi]\niterations = 0", "mppi.iterations"),
        ("[cost]\nproximity_weight = -1.0", "cost"),
        ("[cost]\nbeta = 0.0", "cost.beta"),
        ("[cost]\nproximity_decay = 1.5", "cost.proximity_decay"),
        ("[cost]\nproximity_cap = 0.5", "cost.proximity_cap"),
        ("[cost]\nspeed_weight = -1.0", "cost.speed_weight"),
        ("[cost]\nspeed_limit_mps = inf", "cost.speed_limit_mps"),
        ("[cost]\nspeed_zone_m = -1.0", "cost.speed_zone_m"),
        ("[cost]\nprediction_margin_gain = -0.5", "cost.prediction_margin_gain"),
        ("[cost]\nprediction_margin_max_m = inf", "cost.prediction_margin_max_m"),
        ("[cost]\nprediction_margin_min_speed_mps = -1", "cost.prediction_margin_min_speed_mps"),
        ("[horizon]\nepisode_steps = 0", "horizon.episode_steps"),
        ("[warm]\ntau = 1.0", "warm.tau"),
        ("[warm]\ntau = 0.5\n[sampler]\nwarm_schedule = [0.5, 1.0]", "warm.tau"),
        ("[sampler]\nw_safe_scale = nan", "sampler.w_safe_scale"),
        ("[sampler]\narrival_speed = -1.0", "sampler.arrival_speed"),
        ("[refine]\ndiversity_m = inf", "refine.diversity_m"),
        ("[refine]\ndiversity_steps = 0", "refine.diversity_steps"),
        ("[warm]\nrestart_clearance_m = -0.5", "warm.restart_clearance_m"),
        ("[warm]\nrestart_clearance_m = inf", "warm.restart_clearance_m"),
        ("[warm]\nrestart_steps = 0", "warm.restart_steps"),
        ("[anytime]\nbudget_ms = -1.0", "anytime.budget_ms"),
        ("[anytime]\nmargin = nan", "anytime.margin"),
        ("[anytime]\nrelease = 0.0", "anytime.release"),
        ("[anytime]\nrelease = 1.5", "anytime.release"),
    ];
    for (text, key) in cases {
        let c = PlannerConfig::parse("bad.toml", text).unwrap();
        let e = err(c.settings("cfm-mppi-star", RobotKind::Unicycle));
        assert!(e.contains(&format!("{key}:")) && e.contains("bad.toml"), "{text:?} gave {e}");
    }
    let e =
        err(PlannerConfig::builtin().with_set("mppi.lambda=-1").and_then(|c| c.settings("mppi", RobotKind::Unicycle)));
    assert!(e.contains("mppi.lambda:"), "{e}");
}

#[test]
fn layers_apply_lowest_first() {
    let text = "
        [cost]
        goal_weight = 1.0
        [robot.unicycle.cost]
        goal_weight = 2.0
        [planner.mppi.cost]
        goal_weight = 3.0
        [planner.mppi.robot.unicycle.cost]
        goal_weight = 4.0
    ";
    let c = PlannerConfig::parse("l.toml", text).unwrap();
    let g = |c: &PlannerConfig, p: &str, k| c.settings(p, k).unwrap().cost.goal_weight;
    assert_eq!(g(&c, "cfm", RobotKind::DoubleIntegrator), 1.0);
    assert_eq!(g(&c, "cfm", RobotKind::Unicycle), 2.0);
    assert_eq!(g(&c, "mppi", RobotKind::DoubleIntegrator), 3.0);
    assert_eq!(g(&c, "mppi", RobotKind::Unicycle), 4.0);
    let c = c.with_set("cost.goal_weight=5").unwrap();
    assert_eq!(g(&c, "mppi", RobotKind::Unicycle), 5.0, "--set is the top layer");
    let c = c.with_set("planner.cfm.cost.goal_weight=6").unwrap();
    assert_eq!((g(&c, "cfm", RobotKind::Unicycle), g(&c, "mppi", RobotKind::Unicycle)), (6.0, 5.0));
    assert_eq!(c.label().sets, "cost.goal_weight=5;planner.cfm.cost.goal_weight=6");
    assert!(c.label().to_string().ends_with(" config_set=cost.goal_weight=5;planner.cfm.cost.goal_weight=6"));
}

#[test]
fn w_safe_scale_and_warm_tau_are_replaced_not_compounded() {
    let c = PlannerConfig::parse("s.toml", "[sampler]\nw_safe_scale = 2.0\n").unwrap();
    let w = |c: &PlannerConfig| c.settings("cfm", RobotKind::Unicycle).unwrap().sampler.w_safe.to_vec();
    assert_eq!(w(&c), vec![0.2, 0.6, 1.0, 1.4, 1.8]);
    let c = c.with_set("sampler.w_safe_scale=0.5").unwrap();
    assert_eq!(w(&c), vec![0.05, 0.15, 0.25, 0.35, 0.45]);
    let c = c.with_set("sampler.w_safe=[1.0, 2.0]").unwrap();
    assert_eq!(w(&c), vec![0.5, 1.0], "the scale applies to the final weights");

    let c = PlannerConfig::builtin().with_set("warm.tau=0.5").unwrap();
    let s = c.settings("cfm", RobotKind::Unicycle).unwrap();
    assert_eq!(&s.sampler.warm_schedule[..], &[0.5, 0.8, 0.85, 0.9, 0.92, 0.94, 0.96, 0.98, 1.0]);
    let c = c.with_set("sampler.cold_schedule=[0.0, 0.6, 1.0]").unwrap();
    let s = c.settings("cfm", RobotKind::Unicycle).unwrap();
    assert_eq!(&s.sampler.warm_schedule[..], &[0.5, 0.6, 1.0], "built from the final cold schedule");
    let c = PlannerConfig::parse("t.toml", "[warm]\ntau = 0.5\n[robot.unicycle.sampler]\nwarm_schedule = [0.9, 1.0]")
        .unwrap();
    let s = c.settings("cfm", RobotKind::Unicycle).unwrap();
    assert_eq!(&s.sampler.warm_schedule[..], &[0.9, 1.0], "a higher warm schedule cancels a lower tau");
}

#[test]
fn sets_parse_bare_words_numbers_and_arrays() {
    let c = PlannerConfig::builtin()
        .with_set("frame=world")
        .unwrap()
        .with_set("warm.source=none")
        .unwrap()
        .with_set("horizon.mode=receding")
        .unwrap()
        .with_set("refine.sigma = [0.1, 0.2]")
        .unwrap()
        .with_set("refine.modes=4")
        .unwrap();
    let s = c.settings("cfm-mppi-star", RobotKind::Unicycle).unwrap();
    assert_eq!((s.frame, s.warm, s.horizon, s.modes), (FrameAxis::World, None, HorizonMode::Receding, 4));
    assert_eq!(s.refine.sigma, flowmppi_core::Vec2::new(0.1, 0.2));
    let s = PlannerConfig::builtin().with_set("warm.source=refined").unwrap().settings("cfm", RobotKind::Unicycle);
    assert_eq!(s.unwrap().warm, Some(WarmSource::Refined));
    for bad in ["novalue", "=1", "a..b=1", "sampler.nope=1", "sampler=1", "cost.goal_weight.x=1", "frame=sideways"] {
        assert!(PlannerConfig::builtin().with_set(bad).is_err(), "{bad}");
    }
    let e = err(PlannerConfig::builtin().with_set("sampler.nope=1"));
    assert!(e.contains("--set sampler.nope=1") && e.contains("nope"), "{e}");
}

#[test]
fn resolved_toml_round_trips_and_label_hashes_the_bytes() {
    let c = PlannerConfig::builtin().with_set("sampler.w_safe_scale=1.5").unwrap().with_set("warm.tau=0.6").unwrap();
    for kind in KINDS {
        for name in planners::NAMES {
            let text = toml::to_string(&c.settings(name, kind).unwrap().to_layer()).unwrap();
            let again = PlannerConfig::parse("resolved", &text).unwrap().settings(name, kind).unwrap();
            assert_eq!(again, c.settings(name, kind).unwrap(), "{name} {kind:?}:\n{text}");
        }
    }
    let other =
        PlannerConfig::builtin().with_set("sampler.w_safe_scale=3").unwrap().with_set("mppi.samples=7").unwrap();
    let r = |c: &PlannerConfig, p| c.resolved_toml(p, RobotKind::Unicycle).unwrap();
    assert_eq!(r(&c, "mppi"), r(&other.with_set("mppi.samples=2000").unwrap(), "mppi"), "MPPI reads no sampler key");
    assert_eq!(r(&c, "cfm"), r(&c.with_set("mppi.samples=7").unwrap(), "cfm"), "CFM reads no mppi key");
    assert_ne!(r(&c, "cfm"), r(&other, "cfm"));
    let c = PlannerConfig::parse("h.toml", "").unwrap();
    assert_eq!(c.label().sha256, "e3b0c44298fc1c14", "SHA-256 of no bytes");
    assert_eq!(c.label().to_string(), "config=h.toml config_sha256=e3b0c44298fc1c14");
}

#[test]
fn builtin_names_stand_for_the_shipped_files() {
    assert_eq!(PlannerConfig::from_file(Path::new("reference")).unwrap(), PlannerConfig::reference());
    assert_eq!(PlannerConfig::from_file(Path::new("default")).unwrap(), PlannerConfig::builtin());
    let e = err(PlannerConfig::from_file(Path::new("/nonexistent/x.toml")));
    assert!(e.contains("/nonexistent/x.toml"), "{e}");
}

#[test]
fn shorthand_flags_are_overrides() {
    let a = PlannerConfigArgs {
        frame: Some(planners::FrameArg::World),
        warm_from: Some(planners::WarmArg::Refined),
        warm_tau: Some(0.5),
        horizon: Some(HorizonArg::Receding),
        set: vec!["refine.modes=3".into()],
        ..PlannerConfigArgs::default()
    };
    let c = a.load().unwrap();
    let s = c.settings("cfm-mppi-star", RobotKind::Unicycle).unwrap();
    assert_eq!(
        (s.frame, s.warm, s.horizon, s.modes),
        (FrameAxis::World, Some(WarmSource::Refined), HorizonMode::Receding, 3)
    );
    assert_eq!(s.sampler.warm_schedule[0], 0.5);
    assert_eq!(c.label().sets, "frame=world;warm.source=refined;warm.tau=0.5;horizon.mode=receding;refine.modes=3");
}

#[test]
fn ddim_keys_reach_the_diffusion_planners_only() {
    use flowmppi_core::guidance::sampler::{DdimConfig, Generator, RewardOn};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/diffusion-fast.toml");
    let fast = PlannerConfig::from_file(&path).unwrap();
    let ten = Generator::Ddim(DdimConfig { steps: 10, guided_steps: 10, reward_on: RewardOn::Noisy });
    for kind in KINDS {
        for name in ["diff-mppi", "diff-mppi-star"] {
            assert_eq!(fast.settings(name, kind).unwrap().sampler.generator, ten, "{name}");
            let d = PlannerConfig::builtin().settings(name, kind).unwrap().sampler.generator;
            assert_eq!(d, Generator::Ddim(DdimConfig::default()), "{name}");
        }
        assert_eq!(fast.settings("cfm-mppi-star", kind).unwrap().sampler.generator, Generator::Flow);
        // The file changes nothing else: the flow planners resolve as under the default.
        assert_eq!(
            fast.resolved_toml("cfm-mppi-star", kind).unwrap(),
            PlannerConfig::builtin().resolved_toml("cfm-mppi-star", kind).unwrap()
        );
    }
    // Order of the keys does not matter: steps set after the generator still apply.
    let c = PlannerConfig::builtin()
        .with_set("planner.cfm.sampler.generator=ddim")
        .unwrap()
        .with_set("planner.cfm.sampler.ddim_steps=20")
        .unwrap()
        .with_set("planner.cfm.warm.source=none")
        .unwrap();
    let g = c.settings("cfm", RobotKind::Unicycle).unwrap().sampler.generator;
    assert!(matches!(g, Generator::Ddim(DdimConfig { steps: 20, .. })), "{g:?}");
}

#[test]
fn flow_guidance_keys_reach_the_flow_sampler_and_its_resolved_text() {
    use flowmppi_core::guidance::sampler::RewardOn;
    let base = PlannerConfig::builtin();
    let c = base.with_set("sampler.flow_reward=noisy").unwrap().with_set("sampler.flow_guided_steps=3").unwrap();
    for kind in KINDS {
        let s = c.settings("cfm-mppi-star", kind).unwrap().sampler;
        assert_eq!((s.flow_reward, s.flow_guided_steps), (RewardOn::Noisy, Some(3)));
        let text = c.resolved_toml("cfm-mppi-star", kind).unwrap();
        assert!(text.contains("flow_reward = \"noisy\"") && text.contains("flow_guided_steps = 3"), "{text}");
        // The resolved text reads back to the same settings.
        let back = PlannerConfig::parse("resolved", &text).unwrap();
        assert_eq!(back.settings("cfm-mppi-star", kind).unwrap().sampler, s);
        // DDIM ignores them, and its resolved text does not carry them.
        let diff = c.resolved_toml("diff-mppi-star", kind).unwrap();
        assert_eq!(diff, base.resolved_toml("diff-mppi-star", kind).unwrap());
    }
    // The unicycle default back at the reference with two sets: the same text.
    let undo =
        base.with_set("sampler.flow_reward=predicted").unwrap().with_set("sampler.flow_guided_steps=15").unwrap();
    let s = undo.settings("cfm-mppi-star", RobotKind::Unicycle).unwrap().sampler;
    assert_eq!((s.flow_reward, s.flow_guided_steps), (RewardOn::Predicted, None));
    assert!(!undo.resolved_toml("cfm-mppi-star", RobotKind::Unicycle).unwrap().contains("flow_"));
    let err = base.with_set("sampler.flow_reward=sideways").unwrap_err().to_string();
    assert!(err.contains("flow_reward"), "{err}");
}

#[test]
fn prediction_margin_keys_reach_every_planners_cost_and_the_resolved_text_only_when_on() {
    let base = PlannerConfig::reference();
    let on = base
        .with_set("cost.prediction_margin_gain=0.25")
        .unwrap()
        .with_set("cost.prediction_margin_max_m=0.2")
        .unwrap();
    for planner in ["cfm-mppi-star", "cfm", "mppi", "cfm-mppi"] {
        for kind in KINDS {
            let c = on.settings(planner, kind).unwrap().cost;
            assert_eq!((c.prediction_margin_gain, c.prediction_margin_max_m), (0.25, 0.2), "{planner} {kind:?}");
            let text = on.resolved_toml(planner, kind).unwrap();
            assert!(
                text.contains("prediction_margin_gain = 0.25") && text.contains("prediction_margin_max_m = 0.2"),
                "{text}"
            );
            let back = PlannerConfig::parse("resolved", &text).unwrap();
            assert_eq!(back.settings(planner, kind).unwrap().cost, c);
            // The least speed is written only when set, so that the margin's configurations
            // from before the key keep their hashes; set, it reaches the cost and reads back.
            assert!(!text.contains("prediction_margin_min_speed_mps"), "{text}");
            let fast = on.with_set("cost.prediction_margin_min_speed_mps=2").unwrap();
            let cf = fast.settings(planner, kind).unwrap().cost;
            assert_eq!(cf.prediction_margin_min_speed_mps, 2.0, "{planner} {kind:?}");
            let text = fast.resolved_toml(planner, kind).unwrap();
            assert!(text.contains("prediction_margin_min_speed_mps = 2.0"), "{text}");
            assert_eq!(PlannerConfig::parse("resolved", &text).unwrap().settings(planner, kind).unwrap().cost, cf);
            // Off (the reference): the resolved text, and so every run key and hash, is what
            // it was before the margin existed.
            let off = base.resolved_toml(planner, kind).unwrap();
            assert!(!off.contains("prediction_margin"), "{off}");
            assert_eq!(base.settings(planner, kind).unwrap().cost.prediction_margin_gain, 0.0);
        }
    }
    // The built-in default has it nowhere; configs/prediction-margin.toml on CFM-MPPI* only.
    let builtin = PlannerConfig::builtin();
    let margin =
        PlannerConfig::from_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/prediction-margin.toml"))
            .unwrap();
    for planner in ["cfm-mppi-star", "cfm", "mppi", "cfm-mppi", "diff-mppi-star"] {
        for kind in KINDS {
            let want = if planner == "cfm-mppi-star" { 0.15 } else { 0.0 };
            assert_eq!(builtin.settings(planner, kind).unwrap().cost.prediction_margin_gain, 0.0, "{planner} {kind:?}");
            let m = margin.settings(planner, kind).unwrap();
            assert_eq!(m.cost.prediction_margin_gain, want, "{planner} {kind:?}");
            if planner == "cfm-mppi-star" {
                // Everything else is the default's.
                let d = builtin.settings(planner, kind).unwrap();
                assert_eq!(m.cost.radius_m, d.cost.radius_m);
                assert_eq!(m.keep_previous_plan, d.keep_previous_plan);
            }
        }
    }
}

#[test]
fn speed_keys_reach_every_planners_cost_and_the_resolved_text_only_when_on() {
    let base = PlannerConfig::builtin();
    let on = base
        .with_set("cost.speed_weight=5")
        .unwrap()
        .with_set("cost.speed_limit_mps=0.5")
        .unwrap()
        .with_set("cost.speed_zone_m=1.5")
        .unwrap()
        .with_set("cost.speed_towards_humans=true")
        .unwrap();
    for planner in ["cfm-mppi-star", "cfm", "mppi"] {
        for kind in KINDS {
            let c = on.settings(planner, kind).unwrap().cost;
            assert_eq!(
                (c.speed_weight, c.speed_limit_mps, c.speed_zone_m, c.speed_towards_humans),
                (5.0, 0.5, 1.5, true),
                "{planner} {kind:?}"
            );
            let text = on.resolved_toml(planner, kind).unwrap();
            assert!(text.contains("speed_towards_humans = true") && text.contains("speed_zone_m = 1.5"), "{text}");
            let back = PlannerConfig::parse("resolved", &text).unwrap();
            assert_eq!(back.settings(planner, kind).unwrap().cost, c);
            // Off (the default): the resolved text, and so every run key and hash, is what it
            // was before the speed term existed.
            let off = base.resolved_toml(planner, kind).unwrap();
            assert!(!off.contains("speed_"), "{off}");
            assert_eq!(base.settings(planner, kind).unwrap().cost.speed_weight, 0.0);
        }
    }
    let e = base.with_set("cost.speed_towards_humans=sometimes").unwrap_err().to_string();
    assert!(e.contains("speed_towards_humans"), "{e}");
}

#[test]
fn normals_reach_every_planner_and_the_resolved_text_only_for_the_ziggurat() {
    use flowmppi_core::{planner::Refinement, rng::NormalMethod};
    let base = PlannerConfig::builtin();
    let zig = base.with_set("normals=ziggurat").unwrap();
    for planner in ["cfm-mppi-star", "cfm", "diff-mppi-star", "mppi"] {
        for kind in KINDS {
            let s = zig.settings(planner, kind).unwrap();
            assert_eq!(s.normals, NormalMethod::Ziggurat, "{planner} {kind:?}");
            assert_eq!(s.cfm(Refinement::ModeSelective).normals, NormalMethod::Ziggurat);
            assert_eq!(s.mppi_planner().normals, NormalMethod::Ziggurat);
            let text = zig.resolved_toml(planner, kind).unwrap();
            assert!(text.contains("normals = \"ziggurat\""), "{text}");
            // The text reads back to the same planner (plain MPPI's text has only its keys).
            let back = PlannerConfig::parse("resolved", &text).unwrap().settings(planner, kind).unwrap();
            if planner == "mppi" {
                assert_eq!(back.mppi_planner(), s.mppi_planner());
            } else {
                assert_eq!(back.cfm(Refinement::ModeSelective), s.cfm(Refinement::ModeSelective), "{planner}");
            }
            // The polar method (the default, and `normals = "polar"` said out loud) keeps the
            // resolved text, and so every run key and hash, as it was before the key existed.
            let off = base.resolved_toml(planner, kind).unwrap();
            assert!(!off.contains("normals"), "{off}");
            let said = base.with_set("normals=polar").unwrap().resolved_toml(planner, kind).unwrap();
            assert_eq!(said, off);
            assert_eq!(base.settings(planner, kind).unwrap().normals, NormalMethod::Polar);
        }
    }
    let e = base.with_set("normals=box-muller").unwrap_err().to_string();
    assert!(e.contains("normals"), "{e}");
}

#[test]
fn keep_previous_plan_reaches_the_cfm_planners_and_the_resolved_text_only_when_on() {
    use flowmppi_core::planner::Refinement;
    let kept = |c: &PlannerConfig, planner: &str, kind| {
        c.settings(planner, kind).unwrap().cfm(Refinement::ModeSelective).keep_previous_plan
    };
    for base in [PlannerConfig::reference(), PlannerConfig::builtin()] {
        let on = base.with_set("refine.keep_previous_plan=true").unwrap();
        for planner in ["cfm-mppi-star", "cfm-mppi", "cfm", "diff-mppi-star"] {
            for kind in KINDS {
                let s = on.settings(planner, kind).unwrap();
                assert!(kept(&on, planner, kind), "{planner} {kind:?}");
                let text = on.resolved_toml(planner, kind).unwrap();
                assert!(text.contains("keep_previous_plan = true"), "{text}");
                let back = PlannerConfig::parse("resolved", &text).unwrap().settings(planner, kind).unwrap();
                assert_eq!(back.cfm(Refinement::ModeSelective), s.cfm(Refinement::ModeSelective), "{planner}");
                // Off (`false` said out loud): the resolved text, and so every run key and
                // hash, is what it was before the key existed.
                let off = base.with_set("refine.keep_previous_plan=false").unwrap();
                assert!(!kept(&off, planner, kind), "{planner} {kind:?}");
                let text = off.resolved_toml(planner, kind).unwrap();
                assert!(!text.contains("keep_previous_plan"), "{text}");
                let unset = PlannerConfig::reference().resolved_toml(planner, kind).unwrap();
                if base == PlannerConfig::reference() {
                    assert_eq!(text, unset, "{planner} {kind:?}");
                }
            }
        }
    }
    // The built-in default keeps it for CFM-MPPI* on the unicycle only; the microcontroller
    // configuration for CFM-MPPI* on every robot.
    let builtin = PlannerConfig::builtin();
    let mcu = PlannerConfig::from_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/mcu.toml")).unwrap();
    for planner in ["cfm-mppi-star", "cfm-mppi", "cfm", "diff-mppi-star"] {
        for kind in KINDS {
            let star = planner == "cfm-mppi-star";
            assert_eq!(kept(&builtin, planner, kind), star && kind == RobotKind::Unicycle, "{planner} {kind:?}");
            assert_eq!(kept(&mcu, planner, kind), star, "mcu {planner} {kind:?}");
        }
    }
    let e = PlannerConfig::builtin().with_set("refine.keep_previous_plan=sometimes").unwrap_err().to_string();
    assert!(e.contains("keep_previous_plan"), "{e}");
}

#[test]
fn keep_braking_plan_reaches_the_cfm_planners_and_the_resolved_text_only_when_on() {
    use flowmppi_core::planner::Refinement;
    let braking = |c: &PlannerConfig, planner: &str, kind| {
        c.settings(planner, kind).unwrap().cfm(Refinement::ModeSelective).keep_braking_plan
    };
    for base in [PlannerConfig::reference(), PlannerConfig::builtin()] {
        let on = base.with_set("refine.keep_braking_plan=true").unwrap();
        let off = base.with_set("refine.keep_braking_plan=false").unwrap();
        for planner in ["cfm-mppi-star", "cfm-mppi", "cfm", "diff-mppi-star"] {
            for kind in KINDS {
                assert!(braking(&on, planner, kind), "{planner} {kind:?}");
                let text = on.resolved_toml(planner, kind).unwrap();
                assert!(text.contains("keep_braking_plan = true"), "{text}");
                let back = PlannerConfig::parse("resolved", &text).unwrap().settings(planner, kind).unwrap();
                let s = on.settings(planner, kind).unwrap();
                assert_eq!(back.cfm(Refinement::ModeSelective), s.cfm(Refinement::ModeSelective), "{planner}");
                // Off: the resolved text (every run key and hash) is what it was before.
                assert!(!braking(&off, planner, kind), "{planner} {kind:?}");
                let text = off.resolved_toml(planner, kind).unwrap();
                assert!(!text.contains("keep_braking_plan"), "{text}");
                assert_eq!(text, base.resolved_toml(planner, kind).unwrap(), "{planner} {kind:?}");
            }
        }
    }
    let e = PlannerConfig::builtin().with_set("refine.keep_braking_plan=maybe").unwrap_err().to_string();
    assert!(e.contains("keep_braking_plan"), "{e}");
}

#[test]
fn goal_plan_speed_reaches_the_cfm_planners_and_the_resolved_text_only_when_on() {
    use flowmppi_core::planner::Refinement;
    let speed = |c: &PlannerConfig, planner: &str, kind| {
        c.settings(planner, kind).unwrap().cfm(Refinement::ModeSelective).goal_plan_speed
    };
    for base in [PlannerConfig::reference(), PlannerConfig::builtin()] {
        let on = base.with_set("refine.goal_plan_speed=1.2").unwrap();
        let off = base.with_set("refine.goal_plan_speed=0").unwrap();
        for planner in ["cfm-mppi-star", "cfm-mppi", "cfm", "diff-mppi-star"] {
            for kind in KINDS {
                assert_eq!(speed(&on, planner, kind), 1.2, "{planner} {kind:?}");
                let text = on.resolved_toml(planner, kind).unwrap();
                assert!(text.contains("goal_plan_speed = 1.2"), "{text}");
                let back = PlannerConfig::parse("resolved", &text).unwrap().settings(planner, kind).unwrap();
                let s = on.settings(planner, kind).unwrap();
                assert_eq!(back.cfm(Refinement::ModeSelective), s.cfm(Refinement::ModeSelective), "{planner}");
                // Off: the resolved text (every run key and hash) is what it was before.
                assert_eq!(speed(&off, planner, kind), 0.0, "{planner} {kind:?}");
                let text = off.resolved_toml(planner, kind).unwrap();
                assert!(!text.contains("goal_plan_speed"), "{text}");
                assert_eq!(text, base.resolved_toml(planner, kind).unwrap(), "{planner} {kind:?}");
            }
        }
    }
    for bad in ["refine.goal_plan_speed=fast", "refine.goal_plan_speed=-1"] {
        let e = PlannerConfig::builtin().with_set(bad).and_then(|c| c.settings("cfm-mppi-star", KINDS[0]).map(|_| ()));
        let e = e.unwrap_err().to_string();
        assert!(e.contains("goal_plan_speed"), "{bad}: {e}");
    }
}

#[test]
fn the_double_integrators_speed_limit_reaches_its_robot_and_nothing_else() {
    use flowmppi_core::{DoubleIntegrator, Robot};
    let di = RobotKind::DoubleIntegrator;
    for base in [PlannerConfig::reference(), PlannerConfig::builtin()] {
        for set in ["robot.double-integrator.dynamics.max_speed_mps=2", "dynamics.max_speed_mps=2"] {
            let on = base.with_set(set).unwrap();
            for planner in planners::NAMES {
                let want = Robot::DoubleIntegrator(DoubleIntegrator { max_speed: 2.0, ..DoubleIntegrator::default() });
                assert_eq!(on.robot(planner, di).unwrap(), want, "{set} {planner}");
                let text = on.resolved_toml(planner, di).unwrap();
                assert!(text.contains("max_speed_mps = 2.0"), "{text}");
                assert_eq!(PlannerConfig::parse("resolved", &text).unwrap().robot(planner, di).unwrap(), want);
                // The other robots keep their model, text and hash.
                for kind in [RobotKind::Unicycle, RobotKind::SingleIntegrator] {
                    assert_eq!(on.robot(planner, kind).unwrap(), kind.model());
                    assert_eq!(on.resolved_toml(planner, kind).unwrap(), base.resolved_toml(planner, kind).unwrap());
                }
                // Without the key: the reference model, and the text of before the key.
                assert_eq!(base.robot(planner, di).unwrap(), di.model());
                assert!(!base.resolved_toml(planner, di).unwrap().contains("dynamics"));
            }
            // A planner built for another model than the configuration's is refused.
            let e = err(planners::build_with("mppi", di.model(), 0, None, &on).map(|p| p.name()));
            assert!(e.contains("robot model"), "{e}");
            assert!(planners::build_with("mppi", on.robot("mppi", di).unwrap(), 0, None, &on).is_ok());
        }
    }
    for bad in ["0", "-1", "nan", "fast"] {
        let e = PlannerConfig::builtin()
            .with_set(&format!("robot.double-integrator.dynamics.max_speed_mps={bad}"))
            .and_then(|c| c.settings("mppi", RobotKind::DoubleIntegrator).map(|_| ()));
        let e = format!("{:#}", e.unwrap_err());
        assert!(e.contains("max_speed_mps"), "{bad}: {e}");
    }
    // One robot for every planner: not per planner, and not on the unicycle.
    for bad in ["planner.mppi.dynamics.max_speed_mps=2", "robot.unicycle.dynamics.max_speed_mps=2"] {
        let e = format!("{:#}", PlannerConfig::builtin().with_set(bad).unwrap_err());
        assert!(e.contains("dynamics"), "{bad}: {e}");
    }
}

#[test]
fn the_goal_hold_is_off_by_default_and_its_keys_reach_every_planner() {
    use flowmppi_core::goal_hold::GoalHoldConfig;
    use flowmppi_core::{Observation, RobotState, Vec2};
    let kinds = [RobotKind::Unicycle, RobotKind::DoubleIntegrator];
    let want = GoalHoldConfig { radius_m: 0.05, ..GoalHoldConfig::default() };
    for base in [PlannerConfig::reference(), PlannerConfig::builtin()] {
        let on = base.with_set("goal_hold.radius_m=0.05").unwrap();
        for planner in planners::NAMES {
            for kind in kinds {
                assert_eq!(on.settings(planner, kind).unwrap().goal_hold, want, "{planner} {kind:?}");
                // Off: the text (and so the hash) of before the key.
                assert!(!base.settings(planner, kind).unwrap().goal_hold.is_on());
                assert!(!base.resolved_toml(planner, kind).unwrap().contains("goal_hold"));
                let text = on.resolved_toml(planner, kind).unwrap();
                assert!(text.contains("[goal_hold]") && text.contains("radius_m = 0.05"), "{text}");
                let back = PlannerConfig::parse("resolved", &text).unwrap();
                assert_eq!(back.settings(planner, kind).unwrap().goal_hold, want);
            }
        }
        // Per robot, as any table.
        let uni = base.with_set("robot.unicycle.goal_hold.radius_m=0.05").unwrap();
        assert_eq!(uni.settings("mppi", RobotKind::Unicycle).unwrap().goal_hold, want);
        assert!(!uni.settings("mppi", RobotKind::DoubleIntegrator).unwrap().goal_hold.is_on());
        // A planner built with it stands at its goal; without it, it does not say so.
        for (cfg, holds) in [(&on, true), (&base, false)] {
            let robot = cfg.robot("mppi", RobotKind::Unicycle).unwrap();
            let mut p = planners::build_with("mppi", robot, 0, None, cfg).unwrap();
            let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(0.01, 0.0), humans: &[] };
            let control = p.plan(&obs).unwrap().control;
            assert_eq!(p.last_step_held_goal(), holds);
            if holds {
                assert_eq!(control, Vec2::zeros());
            }
        }
    }
    // configs/robot.toml is the default as results/2026-12-24-goal-hold/ ran it.
    let robot = PlannerConfig::from_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/robot.toml")).unwrap();
    let measured = PlannerConfig::builtin().with_set("horizon.mode=receding").unwrap();
    let measured = measured.with_set("goal_hold.radius_m=0.05").unwrap();
    for planner in planners::NAMES {
        for kind in kinds {
            assert_eq!(robot.settings(planner, kind).unwrap(), measured.settings(planner, kind).unwrap(), "{planner}");
        }
    }
    for (bad, key) in [
        ("goal_hold.radius_m=-1", "goal_hold.radius_m"),
        ("goal_hold.radius_m=nan", "goal_hold.radius_m"),
        ("goal_hold.clearance_m=-0.1", "goal_hold.clearance_m"),
        ("goal_hold.lookahead_steps=0", "goal_hold.lookahead_steps"),
        ("goal_hold.lookahead_steps=51", "goal_hold.lookahead_steps"),
        ("goal_hold.radius=0.1", "radius"),
    ] {
        let e =
            PlannerConfig::builtin().with_set(bad).and_then(|c| c.settings("mppi", RobotKind::Unicycle).map(|_| ()));
        let e = format!("{:#}", e.unwrap_err());
        assert!(e.contains(key), "{bad}: {e}");
    }
}
