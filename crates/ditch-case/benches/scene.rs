//! One whole scene step of a coupled case: ditching_2d_6deg (a rigid plate strip at
//! 40 m/s in contact with about 30,000 particles in a translating periodic domain, a
//! damping zone, three gauges), taken once the plate is wetted. What a user's run costs
//! per step, beside the bare fluid step of ditch-sph's bench.
// criterion_group! generates an undocumented `pub fn`.
#![allow(missing_docs)]

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ditch_case::Case;
use ditch_case::build::build;
use ditch_kernels::Wendland;
use ditch_math::DVec2;

fn step(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/ditching_2d_6deg.ron");
    let case = Case::load(&path).expect("the default case");
    let mut scene = build::<DVec2, Wendland>(&case).expect("its scene");
    // 10 ms in: the plate's rear third is wetted and the spray has formed
    while scene.t < 0.01 {
        scene.step().expect("a sane run");
    }
    let mut g = c.benchmark_group("scene_step");
    g.sample_size(20).measurement_time(std::time::Duration::from_secs(10));
    g.throughput(Throughput::Elements(scene.fluid.n_fluid() as u64));
    g.bench_function("ditching_2d_6deg", |b| b.iter(|| scene.step().expect("a sane run")));
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
