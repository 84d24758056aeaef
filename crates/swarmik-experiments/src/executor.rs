//! The real executor: one experiment run = one swarm run of `swarmik` on a paper robot.
//!
//! A [`Cell`]'s algorithm and parameters become a [`SwarmConfig`]:
//! * `pso` with `w`, `c1`, `c2` — constant parameters (Tables 7–14);
//! * `pso1`..`pso13`, `ldiw`, `nldiw`, `mldiw`, `mu-mldiw`, `mu-nldiw` with `w_start`, `w_end`
//!   (and `variant` for MLDIW, `n` for NLDIW) — the presets of `swarmik::pso::schedule`;
//! * `spso`, `mupso` — the constriction parameters, without and with mutation.

use crate::config::{Cell, TargetChoice};
use crate::record::RunOutcome;
use crate::runner::{Executor, RunSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use swarmik::goal::Goal;
use swarmik::ik::objective::{PoseObjective, DEFAULT_LAMBDA_M_PER_RAD};
use swarmik::model::JointKind;
use swarmik::pso::{
    preset, preset_with_range, BoundaryMode, CurveRecorder, InertiaLaw, MldiwVariant, NoObserver,
    Schedule, Swarm, SwarmConfig,
};
use swarmik::Robot;
use swarmik::Tolerances;

/// Runs cells with the swarm. Robots are loaded once.
#[derive(Debug)]
pub struct SwarmExecutor {
    robots: BTreeMap<String, Robot>,
    paper_limits: bool,
    tolerances: Tolerances,
    lambda_m_per_rad: f64,
}

impl SwarmExecutor {
    /// An executor for `robots` (built-in names or robot files), judging success with the
    /// default tolerances (1 µm, 1e-6 rad).
    pub fn new(robots: &[String], paper_limits: bool) -> swarmik::Result<SwarmExecutor> {
        let mut map = BTreeMap::new();
        for r in robots {
            map.insert(r.clone(), swarmik::model::load(r)?);
        }
        Ok(SwarmExecutor {
            robots: map,
            paper_limits,
            tolerances: Tolerances::default(),
            lambda_m_per_rad: DEFAULT_LAMBDA_M_PER_RAD,
        })
    }

    /// The swarm configuration of a cell.
    pub fn swarm_config(
        cell: &Cell,
        iterations: usize,
        swarm: usize,
        paper_limits: bool,
    ) -> Result<SwarmConfig, String> {
        let p = |k: &str| {
            cell.param(k)
                .ok_or_else(|| format!("cell `{}` lacks parameter `{k}`", cell.label))
        };
        let alg = cell.algorithm.as_str();
        let preset = match alg {
            "pso" => swarmik::pso::Preset {
                schedule: Schedule::constant(p("w")?, p("c1")?, p("c2")?),
                mutation: None,
            },
            "spso" | "mupso" => preset(alg).map_err(|e| e.to_string())?,
            _ => {
                let mut pr = preset_with_range(alg, p("w_start")?, p("w_end")?)
                    .map_err(|e| e.to_string())?;
                if let (Some(v), InertiaLaw::Mldiw { variant, .. }) =
                    (cell.param("variant"), &mut pr.schedule.inertia)
                {
                    *variant = MldiwVariant::from_number(v)
                        .ok_or_else(|| format!("MLDIW variant {v} does not exist (1–5)"))?;
                }
                if let (Some(v), InertiaLaw::Nldiw { n, .. }) =
                    (cell.param("n"), &mut pr.schedule.inertia)
                {
                    *n = v;
                }
                pr
            }
        };
        Ok(SwarmConfig {
            swarm_size: swarm,
            iterations,
            schedule: preset.schedule,
            mutation: preset.mutation,
            boundary: if paper_limits {
                BoundaryMode::penalty()
            } else {
                BoundaryMode::Clamp
            },
            // The paper runs every swarm for the full T iterations; the iteration at which the
            // tolerances were first met is recorded as `goal_iteration`.
            stop_on_goal: false,
            ..SwarmConfig::default()
        })
    }

    /// The target joints of a run.
    pub fn target_joints(robot: &Robot, target: &TargetChoice) -> Result<Vec<f64>, String> {
        match target {
            TargetChoice::Ideal => robot.ideal_joints().map(<[f64]>::to_vec).ok_or_else(|| {
                format!(
                    "robot `{}` has no ideal_joints for the ideal target",
                    robot.name()
                )
            }),
            TargetChoice::Random { seed } => {
                let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                Ok(robot
                    .joints()
                    .iter()
                    .map(|j| j.lower + (j.upper - j.lower) * rng.random::<f64>())
                    .collect())
            }
        }
    }
}

impl Executor for SwarmExecutor {
    fn execute(&self, spec: &RunSpec<'_>) -> Result<RunOutcome, String> {
        let robot = self
            .robots
            .get(&spec.cell.robot)
            .ok_or_else(|| format!("robot `{}` was not loaded", spec.cell.robot))?;
        let q_star = Self::target_joints(robot, &spec.target)?;
        let goal = Goal::from_fk(robot, &q_star).map_err(|e| e.to_string())?;
        let obj = PoseObjective::new(robot, goal, self.lambda_m_per_rad, self.tolerances)
            .map_err(|e| e.to_string())?;
        let cfg = Self::swarm_config(spec.cell, spec.iterations, spec.swarm, self.paper_limits)?;
        let swarm = Swarm::new(cfg.check().map_err(|e| e.to_string())?);
        let mut curve = CurveRecorder::with_capacity(if spec.record_curve {
            spec.iterations + 1
        } else {
            0
        });
        let out = if spec.record_curve {
            swarm.run(&obj, spec.seed, &mut curve, &mut swarmik::pso::NoPolish)
        } else {
            swarm.run(
                &obj,
                spec.seed,
                &mut NoObserver,
                &mut swarmik::pso::NoPolish,
            )
        }
        .map_err(|e| e.to_string())?;
        let mut ws = swarmik::pso::Objective::workspace(&obj);
        let rep = obj.report(&mut ws, &out.best);
        Ok(RunOutcome {
            final_fitness: out.best_fitness,
            success: rep.success,
            position_error: rep.position_error,
            orientation_error: rep.orientation_error,
            iterations: out.iterations,
            last_improvement: out.last_improvement,
            goal_iteration: out.goal_iteration,
            evaluations: out.evaluations,
            time_us: out.elapsed.as_micros() as u64,
            stop: out.stop,
            prismatic: robot
                .joints()
                .iter()
                .map(|j| j.kind == JointKind::Prismatic)
                .collect(),
            joints: out.best,
            target_joints: Some(q_star),
            escaped_but_failed: out.mutations > 0 && !rep.success,
            // The runner thins the curve to the configured number of points.
            curve: spec.record_curve.then_some(curve.best_fitness),
            curve_stride: 1,
        })
    }
}
