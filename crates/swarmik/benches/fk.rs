//! Forward-kinematics throughput: single and batch FK of `articulated6_big` and `dual_arm17`
//! against a naive nalgebra `Matrix4` product chain in the same run.
//!
//! Run: `cargo bench -p swarmik --bench fk`
//!
//! Every benchmark evaluates joint vectors drawn (seeded) inside the limits and reports
//! throughput in joint vectors per second ("elements"); one joint vector gives one pose per
//! end-effector (two for the dual arm). The naive chain builds, for each DH row,
//! `Rz(θ)·Tz(d)·Tx(a)·Rx(α)` as four `Matrix4<f64>` (sin/cos of θ from libm, of α precomputed)
//! and multiplies them out with 4×4 products.
//!
//! On a shared machine, `SWARMIK_BENCH_CPU=1 cargo bench -p swarmik --bench fk` measures the
//! benchmark thread's on-CPU time instead of wall-clock time, so time slices lost to other
//! processes do not count (that clock advances in scheduler ticks, so it uses fewer, longer
//! samples).

mod common;

use common::{on_cpu_requested, OnCpu};
use criterion::measurement::Measurement;
use criterion::{black_box, BenchmarkId, Criterion, SamplingMode, Throughput};
use nalgebra::Matrix4;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Duration;
use swarmik::kinematics::{BatchFk, BatchKernel, FkWorkspace};
use swarmik::model::{FixedTransform, Motion};
use swarmik::{model, Frame, Robot};

/// One DH row of the naive chain, read from the model.
struct NaiveRow {
    parent: Option<usize>,
    a: f64,
    ca: f64,
    sa: f64,
    d: f64,
    theta: f64,
    motion: Motion,
}

/// The naive reference: a plain `Matrix4` product chain over the same rows.
struct Naive {
    rows: Vec<NaiveRow>,
    ees: Vec<usize>,
}

impl Naive {
    fn new(robot: &Robot) -> Naive {
        let rows = robot
            .segments()
            .iter()
            .map(|s| {
                let (a, ca, sa) = match (s.pre, s.post) {
                    (FixedTransform::Identity, FixedTransform::TransXRotX { a, ca, sa }) => {
                        (a, ca, sa)
                    }
                    (FixedTransform::Identity, FixedTransform::Identity) => (0.0, 1.0, 0.0),
                    _ => panic!("the naive chain handles standard DH rows only"),
                };
                NaiveRow {
                    parent: s.parent,
                    a,
                    ca,
                    sa,
                    d: s.d,
                    theta: s.theta(),
                    motion: s.motion,
                }
            })
            .collect();
        let ees = robot.end_effectors().iter().map(|e| e.segment).collect();
        Naive { rows, ees }
    }

    fn fk(&self, q: &[f64], frames: &mut [Matrix4<f64>], out: &mut [Matrix4<f64>]) {
        for (i, r) in self.rows.iter().enumerate() {
            let (theta, d) = match r.motion {
                Motion::Fixed => (r.theta, r.d),
                Motion::Revolute(j) => (r.theta + q[j], r.d),
                Motion::Prismatic(j) => (r.theta, r.d + q[j]),
            };
            let (s, c) = theta.sin_cos();
            #[rustfmt::skip]
            let rz = Matrix4::new(
                c, -s, 0.0, 0.0,
                s, c, 0.0, 0.0,
                0.0, 0.0, 1.0, 0.0,
                0.0, 0.0, 0.0, 1.0,
            );
            let mut tz = Matrix4::identity();
            tz[(2, 3)] = d;
            let mut tx = Matrix4::identity();
            tx[(0, 3)] = r.a;
            #[rustfmt::skip]
            let rx = Matrix4::new(
                1.0, 0.0, 0.0, 0.0,
                0.0, r.ca, -r.sa, 0.0,
                0.0, r.sa, r.ca, 0.0,
                0.0, 0.0, 0.0, 1.0,
            );
            let a = rz * tz * tx * rx;
            frames[i] = match r.parent {
                Some(p) => frames[p] * a,
                None => a,
            };
        }
        for (o, &s) in out.iter_mut().zip(&self.ees) {
            *o = frames[s];
        }
    }
}

fn joint_vectors(robot: &Robot, n: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(0xf0c5);
    (0..n)
        .flat_map(|_| {
            robot
                .joints()
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper))
                .collect::<Vec<_>>()
        })
        .collect()
}

fn bench_robot<M: Measurement>(c: &mut Criterion<M>, name: &str, on_cpu: bool) {
    let robot = model::builtin(name).expect("built-in robot");
    let dof = robot.dof();
    let ne = robot.end_effectors().len();
    let nmax = 1024;
    let qs = joint_vectors(&robot, nmax);
    let naive = Naive::new(&robot);

    // The naive chain computes the same poses (so the comparison is like for like).
    let mut nframes = vec![Matrix4::identity(); robot.segments().len()];
    let mut nout = vec![Matrix4::identity(); ne];
    for q in qs.chunks(dof).take(16) {
        naive.fk(q, &mut nframes, &mut nout);
        for (f, m) in robot.fk(q).expect("valid joints").iter().zip(&nout) {
            assert!((f.to_matrix4() - m).abs().max() < 1e-9);
        }
    }

    let mut group = c.benchmark_group(format!("fk/{name}"));
    group
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sample_size(40);
    if on_cpu {
        // The on-CPU clock advances in scheduler ticks (~4 ms): use few, long, equal samples.
        group
            .sampling_mode(SamplingMode::Flat)
            .measurement_time(Duration::from_secs(6))
            .sample_size(20);
    }

    let mut ws = FkWorkspace::new(&robot);
    let mut out = vec![Frame::IDENTITY; nmax * ne];
    group.throughput(Throughput::Elements(1));
    group.bench_function("single/fk_into", |b| {
        b.iter(|| robot.fk_into(black_box(&qs[..dof]), &mut ws, &mut out[..ne]))
    });
    group.bench_function("single/naive", |b| {
        b.iter(|| naive.fk(black_box(&qs[..dof]), &mut nframes, &mut nout))
    });

    for n in [40usize, nmax] {
        group.throughput(Throughput::Elements(n as u64));
        let q = &qs[..n * dof];
        let mut batch = BatchFk::new(&robot);
        group.bench_with_input(BenchmarkId::new("batch", n), &n, |b, _| {
            b.iter(|| batch.eval(&robot, black_box(q), &mut out[..n * ne]))
        });
        // The same poses through `eval_lanes`, read in place (as the swarm's fitness does).
        group.bench_with_input(BenchmarkId::new("batch_lanes", n), &n, |b, _| {
            b.iter(|| {
                let mut acc = 0.0;
                batch.eval_lanes(&robot, black_box(q), |_, _, poses| {
                    for k in 0..poses.len() {
                        acc += poses.get(k).p[0][0];
                    }
                });
                acc
            })
        });
        if batch.kernel_name() != "portable" {
            let mut portable = BatchFk::new(&robot);
            portable.set_kernel(BatchKernel::Portable);
            group.bench_with_input(BenchmarkId::new("batch_portable", n), &n, |b, _| {
                b.iter(|| portable.eval(&robot, black_box(q), &mut out[..n * ne]))
            });
        }
        group.bench_with_input(BenchmarkId::new("fk_into_loop", n), &n, |b, _| {
            b.iter(|| {
                for (i, qi) in black_box(q).chunks_exact(dof).enumerate() {
                    robot.fk_into(qi, &mut ws, &mut out[i * ne..(i + 1) * ne]);
                }
            })
        });
        let mut nall = vec![Matrix4::identity(); n * ne];
        group.bench_with_input(BenchmarkId::new("naive_loop", n), &n, |b, _| {
            b.iter(|| {
                for (i, qi) in black_box(q).chunks_exact(dof).enumerate() {
                    naive.fk(qi, &mut nframes, &mut nall[i * ne..(i + 1) * ne]);
                }
            })
        });
    }
    group.finish();
}

fn fk_benches<M: Measurement>(c: &mut Criterion<M>, on_cpu: bool) {
    let kernel = BatchFk::new(&model::builtin("scara4").expect("built-in robot")).kernel_name();
    eprintln!("BatchFk kernel on this CPU: {kernel}");
    bench_robot(c, "articulated6_big", on_cpu);
    bench_robot(c, "dual_arm17", on_cpu);
}

fn main() {
    if on_cpu_requested() {
        let mut c = Criterion::default()
            .with_measurement(OnCpu)
            .configure_from_args();
        fk_benches(&mut c, true);
        c.final_summary();
    } else {
        let mut c = Criterion::default().configure_from_args();
        fk_benches(&mut c, false);
        c.final_summary();
    }
}
