//! A picture of a collision-free solution in its scene (`docs/collision.md`): the UR5 of
//! `robots/urdf/ur5_collision.urdf` among the obstacles of `robots/scenes/ur5_table.toml`,
//! seen from the side (x–z) and from above (x–y). The target is the first benchmark target
//! (seed 0) whose plain LM answer from the middle of the limits collides; drawn are that
//! answer (red) and the collision-free solver's (blue), every part as the outline of its
//! projection (from the shapes' support points), the obstacles in grey.
//!
//! ```bash
//! cargo run --release -p swarmik-experiments --example collision_picture -- docs/collision_ur5.png
//! ```

use parry3d_f64::na::{Isometry3, Vector3};
use parry3d_f64::shape::Shape;
use plotters::prelude::*;
use std::path::Path;
use swarmik::collision::{
    solve_collision_free, AllowedCollisions, CollisionModel, CollisionSolveConfig, RobotGeometry,
    Scene,
};
use swarmik::{Algorithm, Goal, Solver, SolverConfig};

type Outline = Vec<(f64, f64)>;

/// The outline of `shape` at `iso` projected on the plane of axes `(u, v)`: its support points
/// in 72 directions of that plane.
fn outline(iso: &Isometry3<f64>, shape: &dyn Shape, u: usize, v: usize) -> Outline {
    let Some(sm) = shape.as_support_map() else {
        return Vec::new();
    };
    (0..72)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 72.0;
            let mut d = Vector3::zeros();
            d[u] = a.cos();
            d[v] = a.sin();
            let p = sm.support_point(iso, &d);
            (p[u], p[v])
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "collision_ur5.png".into());
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let urdf = root.join("robots/urdf/ur5_collision.urdf");
    let robot = swarmik::model::urdf::from_file(&urdf, "base_link", &["tool0"])?;
    let geometry = RobotGeometry::from_urdf_file(&urdf, &robot)?;
    let scene = Scene::from_file(
        root.join("robots/scenes/ur5_table.toml"),
        robot.unit(),
        &geometry,
    )?;
    let acm = AllowedCollisions::compute(&robot, &geometry, 1000, 1)?;
    let model = CollisionModel::new(&robot, geometry, scene, Some(&acm), true, 0.0)?;
    let mut ws = model.workspace(&robot);
    let cases = swarmik::collision::bench::make_collision_free_cases(&robot, &model, 200, 0)?;
    let lm = Solver::with_algorithm(Algorithm::Lm);
    let mut pick = None;
    for (i, c) in cases.iter().enumerate() {
        let goal = Goal::full_pose(c.targets.clone());
        let plain = lm.solve_seeded(&robot, &goal, 1)?;
        if plain.success && !model.check(&robot, &plain.joints, &mut ws)?.collision_free {
            pick = Some((i, goal, plain.joints));
            break;
        }
    }
    let Some((index, goal, plain)) = pick else {
        return Err("no target whose plain LM answer collides".into());
    };
    let sc = SolverConfig {
        timeout_ms: Some(50.0),
        ..Default::default()
    };
    let free = solve_collision_free(
        &robot,
        &goal,
        &model,
        &sc,
        &CollisionSolveConfig::default(),
        1,
    )?;
    if !free.solve.success {
        return Err(format!("target {index}: no collision-free answer").into());
    }
    let c_plain = model.check(&robot, &plain, &mut ws)?;
    println!(
        "target {index}: plain LM min clearance {:.4} m ({:?}); collision-free answer {:.4} m ({:?}), found by {}",
        c_plain.min_clearance.unwrap_or(f64::NAN),
        c_plain.closest_pair,
        free.clearance.min_clearance.unwrap_or(f64::NAN),
        free.clearance.closest_pair,
        free.solve.method
    );

    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../assets/DejaVuSansMono.ttf"),
    )
    .map_err(|_| "the embedded font does not load")?;
    let views = [("side (x–z)", 0usize, 2usize), ("top (x–y)", 0, 1)];
    let area = BitMapBackend::new(&out, (1200, 640)).into_drawing_area();
    area.fill(&WHITE)?;
    let (plots, legend) = area.split_vertically(600);
    let panes = plots.split_evenly((1, 2));
    for ((title, u, v), pane) in views.iter().zip(panes.iter()) {
        let mut chart = ChartBuilder::on(pane)
            .caption(*title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .build_cartesian_2d(-0.9f64..0.9, -0.9f64..0.9)?;
        chart
            .configure_mesh()
            .x_desc(["x (m)", "y (m)", "z (m)"][*u])
            .y_desc(["x (m)", "y (m)", "z (m)"][*v])
            .light_line_style(WHITE)
            .draw()?;
        for o in &model.scene().obstacles {
            let ol = outline(&o.pose, o.shape.as_ref(), *u, *v);
            chart.draw_series(std::iter::once(Polygon::new(
                ol,
                RGBColor(170, 170, 170).filled(),
            )))?;
        }
        for (q, colour) in [
            (&plain, RGBColor(220, 40, 40)),
            (&free.solve.joints, RGBColor(30, 80, 220)),
        ] {
            model.pose(&robot, q, &mut ws);
            let mut shapes: Vec<Outline> = Vec::new();
            model.for_each_part(&ws, |_, iso, shape| {
                shapes.push(outline(iso, shape, *u, *v))
            });
            for ol in shapes {
                chart.draw_series(std::iter::once(Polygon::new(
                    ol.clone(),
                    colour.mix(0.35).filled(),
                )))?;
                let mut closed = ol.clone();
                closed.extend(ol.first().copied());
                chart.draw_series(std::iter::once(PathElement::new(
                    closed,
                    colour.stroke_width(1),
                )))?;
            }
        }
    }
    legend.draw(&Text::new(
        "red: plain LM answer (collides)   blue: collision-free answer   grey: obstacles",
        (20, 10),
        ("sans-serif", 16),
    ))?;
    area.present()?;
    println!("wrote {out}");
    Ok(())
}
