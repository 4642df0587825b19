//! The planner's fast marching: within 2% of Euclidean in free space, within 3% of the exact
//! shortest path around a wall; actions point towards the goal; reaching and no-path answers (a
//! boxed-in agent's without a march).

use aprr_map::{Channel, GoalSpec, MapConfig, Planner, PlannerConfig, SemanticMap};
use aprr_perception::{Detections, Vocabulary};
use aprr_types::{
    Action, DepthImage, Goal, ObjectCategory, Observation, ReceptacleCategory, RgbImage,
};
use glam::Vec2;

fn map_at(yaw: f32) -> SemanticMap {
    let mut map = SemanticMap::new(MapConfig::default()).unwrap();
    let goal = Goal {
        object: ObjectCategory::from_name("cup").unwrap(),
        start_receptacle: ReceptacleCategory::from_name("table").unwrap(),
        goal_receptacle: ReceptacleCategory::from_name("sink").unwrap(),
    };
    let obs = Observation {
        rgb: RgbImage::new(4, 4),
        depth: DepthImage::new(4, 4),
        gps: [0.025, 0.025],
        compass: yaw,
        goal,
        step: 0,
    };
    map.update(
        &obs,
        &Detections::default(),
        &Vocabulary::for_goal(goal),
        None,
    )
    .unwrap();
    map
}

#[test]
fn free_space_distance_is_within_two_percent() {
    let map = map_at(0.0);
    let mut planner = Planner::new(PlannerConfig::default());
    for target in [
        Vec2::new(4.0, 0.0),
        Vec2::new(3.0, 3.0),
        Vec2::new(-2.0, 4.5),
        Vec2::new(0.5, -6.0),
    ] {
        let cell = map.cell_index(target).unwrap();
        let plan = planner.plan(
            &map,
            &GoalSpec {
                cells: &[cell],
                radius_m: 0.0,
            },
            3,
        );
        let g = map.geometry();
        let centre = g.center(cell / g.cols, cell % g.cols);
        let e = (centre - Vec2::new(0.025, 0.025)).length();
        assert!(!plan.no_path && !plan.reached);
        assert!(
            (plan.distance_m - e).abs() <= 0.02 * e,
            "{target}: {} vs {e}",
            plan.distance_m
        );
    }
}

#[test]
fn around_a_wall_the_distance_matches_the_shortest_path() {
    let mut map = map_at(0.0);
    let g = *map.geometry();
    // A wall at x = 1.00-1.05 m from y = -1.5 m to y = 1.0 m.
    let (c, r_lo, r_hi) = (480 + 20, 480 - 30, 480 + 19);
    for r in r_lo..=r_hi {
        let k = g.index(r, c);
        map.layer_mut(Channel::Obstacle)[k] = 1;
        map.touch_cell(k);
    }
    let goal = map.cell_index(Vec2::new(2.0, 0.0)).unwrap();
    map.touch_cell(goal);
    let plan = Planner::new(PlannerConfig::default()).plan(
        &map,
        &GoalSpec {
            cells: &[goal],
            radius_m: 0.0,
        },
        3,
    );
    // The dilated wall (3 cells = 0.15 m) ends at y = 1.05 + 0.15; the path bends around its top.
    let (s, t) = (
        Vec2::new(0.025, 0.025),
        g.center(goal / g.cols, goal % g.cols),
    );
    let top = 1.05 + 0.15;
    let (a, b) = (Vec2::new(1.0 - 0.15, top), Vec2::new(1.05 + 0.15, top));
    let around = (a - s).length() + (b - a).length() + (t - b).length();
    let tight = (Vec2::new(1.0, top) - s).length() + 0.05 + (t - Vec2::new(1.05, top)).length();
    assert!(
        plan.distance_m >= tight * 0.98 && plan.distance_m <= around * 1.03,
        "{} not in [{tight}, {around}]",
        plan.distance_m
    );
}

#[test]
fn actions_turn_towards_the_goal_then_go_forward() {
    let mut planner = Planner::new(PlannerConfig::default());
    let map = map_at(0.0);
    let left = map.cell_index(Vec2::new(0.0, 3.0)).unwrap();
    let ahead = map.cell_index(Vec2::new(3.0, 0.0)).unwrap();
    let right = map.cell_index(Vec2::new(0.0, -3.0)).unwrap();
    let act = |planner: &mut Planner, cell| {
        planner
            .plan(
                &map,
                &GoalSpec {
                    cells: &[cell],
                    radius_m: 0.0,
                },
                3,
            )
            .action
    };
    assert_eq!(act(&mut planner, left), Action::TurnLeft);
    assert_eq!(act(&mut planner, ahead), Action::MoveForward);
    assert_eq!(act(&mut planner, right), Action::TurnRight);
}

#[test]
fn reached_inside_the_goal_region_and_no_path_when_walled_in() {
    let mut planner = Planner::new(PlannerConfig::default());
    let mut map = map_at(0.0);
    let near = map.cell_index(Vec2::new(0.3, 0.0)).unwrap();
    assert!(
        planner
            .plan(
                &map,
                &GoalSpec {
                    cells: &[near],
                    radius_m: 0.5
                },
                3
            )
            .reached
    );
    // A ring of obstacles around the goal.
    let g = *map.geometry();
    let goal = map.cell_index(Vec2::new(3.0, 0.0)).unwrap();
    let (gr, gc) = ((goal / g.cols) as i64, (goal % g.cols) as i64);
    for dr in -10i64..=10 {
        for dc in -10i64..=10 {
            if dr.abs().max(dc.abs()) == 10 {
                let k = g.index((gr + dr) as usize, (gc + dc) as usize);
                map.layer_mut(Channel::Obstacle)[k] = 1;
                map.touch_cell(k);
            }
        }
    }
    assert!(
        planner
            .plan(
                &map,
                &GoalSpec {
                    cells: &[goal],
                    radius_m: 0.0
                },
                1
            )
            .no_path
    );
}

/// A square ring of obstacles `half` cells from the agent's cell, with a gap when `open`.
fn box_in_agent(map: &mut SemanticMap, half: i64, open: bool) {
    let g = *map.geometry();
    let a = map.agent_cell();
    let (ar, ac) = ((a / g.cols) as i64, (a % g.cols) as i64);
    for dr in -half..=half {
        for dc in -half..=half {
            let gap = open && dr == 0 && dc == half;
            if dr.abs().max(dc.abs()) == half && !gap {
                let k = g.index((ar + dr) as usize, (ac + dc) as usize);
                map.layer_mut(Channel::Obstacle)[k] = 1;
                map.touch_cell(k);
            }
        }
    }
}

#[test]
fn a_boxed_in_agent_has_no_path_without_a_march_and_a_gap_lets_it_out() {
    let far = |map: &SemanticMap| map.cell_index(Vec2::new(4.0, 2.0)).unwrap();
    let mut map = map_at(0.0);
    box_in_agent(&mut map, 12, false);
    let mut planner = Planner::new(PlannerConfig::default());
    let goal = [far(&map)];
    let spec = GoalSpec {
        cells: &goal,
        radius_m: 0.0,
    };
    let plan = planner.plan(&map, &spec, 1);
    assert!(plan.no_path && plan.short_term_goal.is_none());
    assert_eq!(planner.solves(), 0, "proved cut off without a march");
    assert!(planner.last_field().0.iter().all(|d| d.is_infinite()));
    // With a gap in the ring (dilation 0 keeps it open) the march runs and finds the way out.
    let mut open = map_at(0.0);
    box_in_agent(&mut open, 12, true);
    let plan = planner.plan(&open, &spec, 0);
    assert!(!plan.no_path && plan.distance_m.is_finite());
    assert_eq!(planner.solves(), 1);
}

#[test]
fn the_shipped_config_holds_the_defaults() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/map.toml");
    assert_eq!(
        aprr_map::MapFile::from_toml_file(&path).unwrap(),
        aprr_map::MapFile::default()
    );
    let e = SemanticMap::new(MapConfig {
        local_cells: 5000,
        ..Default::default()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("local_cells"), "{e}");
}

/// The agent's map at heading 0.4 rad with a wall 50 cells long, 20 columns from the agent's.
fn walled_map() -> SemanticMap {
    let mut walled = map_at(0.4);
    let g = *walled.geometry();
    for r in 480 - 30..=480 + 19 {
        let k = g.index(r, 480 + 20);
        walled.layer_mut(Channel::Obstacle)[k] = 1;
        walled.touch_cell(k);
    }
    walled
}

#[test]
fn a_plan_with_the_last_solves_inputs_reuses_its_field_and_answers_as_a_fresh_planner() {
    let goal_at = |map: &SemanticMap, p: Vec2| map.cell_index(p).unwrap();
    let walled = walled_map();
    let (open, turned) = (map_at(0.0), map_at(1.2));
    let (a, b) = (
        goal_at(&open, Vec2::new(2.0, 0.0)),
        goal_at(&open, Vec2::new(-1.0, 2.5)),
    );
    // (map, goal, whether the last solve had the same inputs): a turn in place keeps the
    // inputs (only the heading differs), another goal or a new wall does not.
    let steps = [
        (&open, a, false),
        (&turned, a, true),
        (&turned, b, false),
        (&open, a, false),
        (&walled, a, false),
        (&walled, a, true),
    ];
    let mut reused = Planner::with_field_margin(PlannerConfig::default(), 1.0);
    for (i, &(map, cell, same)) in steps.iter().enumerate() {
        let spec = GoalSpec {
            cells: &[cell],
            radius_m: 0.5,
        };
        let before = reused.solves();
        let plan = reused.plan(map, &spec, 3);
        assert_eq!(reused.solves() - before, u64::from(!same), "step {i}");
        let mut fresh = Planner::with_field_margin(PlannerConfig::default(), 1.0);
        assert_eq!(plan, fresh.plan(map, &spec, 3), "step {i}");
        assert_eq!(reused.last_field(), fresh.last_field(), "step {i}");
    }
}

#[test]
fn a_field_planner_going_on_with_a_lent_march_answers_as_one_marching_itself() {
    let goal_at = |map: &SemanticMap, p: Vec2| map.cell_index(p).unwrap();
    let walled = walled_map();
    let open = map_at(0.0);
    let (a, b) = (
        goal_at(&open, Vec2::new(2.0, 0.0)),
        goal_at(&open, Vec2::new(-1.0, 2.5)),
    );
    // (map, the lender's goal, the borrower's, whether the borrower goes on with the lent
    // march): the same inputs do (the plain planner stopped at the agent, the field planner
    // marches 1 m farther); another goal does not; the borrower's own last field comes first.
    let steps = [
        (&open, a, a, true),
        (&open, a, b, false),
        (&walled, b, b, true),
        (&walled, b, b, false),
    ];
    let mut lender = Planner::new(PlannerConfig::default());
    let mut borrower = Planner::with_field_margin(PlannerConfig::default(), 1.0);
    let mut cache = aprr_map::DilationCache::default();
    for (i, &(map, lent_goal, goal, resumes)) in steps.iter().enumerate() {
        let spec = |cell: usize| [cell];
        let lender_goal = spec(lent_goal);
        lender.plan(
            map,
            &GoalSpec {
                cells: &lender_goal,
                radius_m: 0.5,
            },
            3,
        );
        let mut lent = lender.lend_march();
        assert!(lent.is_some(), "step {i}");
        let cells = spec(goal);
        let goal_spec = GoalSpec {
            cells: &cells,
            radius_m: 0.5,
        };
        let (solves, resumed) = (borrower.solves(), borrower.resumed());
        let plan = borrower.plan_with(map, &goal_spec, 3, &mut cache, lent.as_mut());
        assert_eq!(borrower.resumed() - resumed, u64::from(resumes), "step {i}");
        let own = u64::from(!resumes && i != 3);
        assert_eq!(borrower.solves() - solves, own, "step {i}");
        lender.take_back_march(lent.unwrap());
        let mut fresh = Planner::with_field_margin(PlannerConfig::default(), 1.0);
        assert_eq!(plan, fresh.plan(map, &goal_spec, 3), "step {i}");
        assert_eq!(borrower.last_field(), fresh.last_field(), "step {i}");
    }
    // The lender has its march back: the same plan again reuses its field.
    let solves = lender.solves();
    lender.plan(
        &walled,
        &GoalSpec {
            cells: &[b],
            radius_m: 0.5,
        },
        3,
    );
    assert_eq!(lender.solves(), solves);
}
