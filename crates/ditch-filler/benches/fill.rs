//! Fill throughput: particles x iterations (EWVT + CGS) per second of a 2D and a 3D fill
//! with a 2:1 size ramp. `cargo bench -p ditch-filler`.
#![allow(missing_docs)] // criterion_group! generates an undocumented function
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ditch_filler::{DomainSpec, FillDim, FillSpec, SizeSpec, fill};
use ditch_math::{DVec2, DVec3};

fn spec(dim: usize, max: &[f64], h0: f64) -> FillSpec {
    let mut dir = vec![0.0; dim];
    dir[0] = 1.0;
    let size = SizeSpec::Ramp { from: h0, to: 2.0 * h0, origin: vec![0.0; dim], direction: dir, length: max[0] };
    let mut s = FillSpec::new(DomainSpec::Box { min: vec![0.0; dim], max: max.to_vec() }, size);
    // A fixed number of iterations, so the work per fill is known.
    s.ewvt.iterations = 40;
    s.ewvt.tolerance = 0.0;
    s.cgs.iterations = 20;
    s.cgs.tolerance = 0.0;
    s
}

fn bench_one<V: FillDim>(c: &mut Criterion, name: &str, spec: &FillSpec) {
    let f = fill::<V>(spec).unwrap();
    let q = &f.quality;
    let work = (q.particles * (q.ewvt_iterations + q.cgs_iterations)) as u64;
    let mut g = c.benchmark_group("fill");
    g.sample_size(10);
    g.throughput(Throughput::Elements(work));
    g.bench_function(format!("{name}_{}particles", q.particles), |b| b.iter(|| fill::<V>(spec).unwrap()));
    g.finish();
}

fn fills(c: &mut Criterion) {
    bench_one::<DVec2>(c, "2d_ramp", &spec(2, &[0.6, 0.3], 0.006));
    bench_one::<DVec3>(c, "3d_ramp", &spec(3, &[0.5, 0.3, 0.3], 0.024));
}

criterion_group!(benches, fills);
criterion_main!(benches);
