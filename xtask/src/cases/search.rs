//! The multilevel_search cases (issue 4): the multi-level Verlet build on a
//! two-scale cloud (radius ratio 4) against a uniform cloud of as many pairs
//! and against a single grid sized by the largest radius. Parameters in
//! `cases/NAME.ron`; limits in `validation/NAME/limits.ron` (the two timing figures
//! gate `cargo xtask bench` only), the reasoning in its README.

use std::time::Instant;

use anyhow::{Context, bail};
use ditch_math::{DVec2, DVec3, Vector};
use ditch_neighbours::{VerletSearch, apply_permutation};
use serde::Deserialize;

use crate::report::CaseRow;
use crate::suite::{Ctx, Output};

/// The benchmarks' clouds.
#[path = "../../../crates/ditch-neighbours/benches/support/clouds.rs"]
mod clouds;
use clouds::two_scale;

/// A case file: lattice blocks (counts per axis, spacing 1 for fine and
/// uniform, `ratio` for coarse), each point jittered by up to ±0.2 spacing
/// (`clouds::two_scale`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Spec {
    /// Fine block (radius `radius`).
    fine: Vec<usize>,
    /// Coarse block beside it along +x (spacing and radius times `ratio`).
    coarse: Vec<usize>,
    /// Uniform block (radius `radius`), about as many pairs as the two-scale cloud.
    uniform: Vec<usize>,
    radius: f64,
    ratio: f64,
    skin: f64,
    /// Timed rebuilds per cloud and search, over four fresh searches (rounded up to a
    /// multiple of 4; the fastest counts).
    reps: usize,
}

/// Run a search case (`cases/NAME.ron` holds the clouds and the search).
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let spec: Spec = ron::from_str(&ctx.text()?).with_context(|| ctx.case_path(ctx.name).display().to_string())?;
    let dim = if ctx.name.ends_with("3d") { 3 } else { 2 };
    if [&spec.fine, &spec.coarse, &spec.uniform].iter().any(|d| d.len() != dim) {
        bail!("{}: fine, coarse and uniform need {dim} counts each", ctx.case_path(ctx.name).display());
    }
    let row = if dim == 2 { measure::<DVec2>(ctx, &spec) } else { measure::<DVec3>(ctx, &spec) }?;
    Ok(row.into())
}

/// Fresh searches per timing.
const SEARCHES: usize = 4;

/// Rebuild timings of one cloud, renumbered in the search grid's cell order
/// (as the solver keeps its particles): fastest rebuild in seconds and list
/// entries.
fn time_rebuilds<V: Vector>(pos: &[V], radius: &[f64], skin: f64, levels: usize, reps: usize) -> (f64, usize) {
    let (mut best, mut pairs) = (f64::INFINITY, 0);
    // Fresh searches (fresh buffers) a few times: the fastest rebuild varies by up to 20 %
    // from one set of allocations to another.
    for _ in 0..SEARCHES {
        let mut s = VerletSearch::new(skin);
        s.set_max_levels(levels);
        s.rebuild(pos, radius);
        let perm = s.grid().sorted_indices().to_vec();
        let (mut p, mut r, mut sp, mut sr) = (pos.to_vec(), radius.to_vec(), Vec::new(), Vec::new());
        apply_permutation(&perm, &mut p, &mut sp);
        apply_permutation(&perm, &mut r, &mut sr);
        for _ in 0..reps / SEARCHES {
            let t = Instant::now();
            s.rebuild(&p, &r);
            best = best.min(t.elapsed().as_secs_f64());
        }
        pairs = s.list().n_pairs();
    }
    (best, pairs)
}

fn measure<V: Vector>(ctx: &mut Ctx, spec: &Spec) -> anyhow::Result<CaseRow> {
    let t0 = Instant::now();
    let ((pos, radius), (uni, uni_r)) =
        two_scale::<V>(&spec.fine, &spec.coarse, &spec.uniform, spec.radius, spec.ratio);

    let reps = spec.reps.max(1).next_multiple_of(SEARCHES);
    let (t_uni, pairs_uni) = time_rebuilds(&uni, &uni_r, spec.skin, VerletSearch::<V>::MAX_LEVELS, reps);
    let (t_two, pairs) = time_rebuilds(&pos, &radius, spec.skin, VerletSearch::<V>::MAX_LEVELS, reps);
    let (t_one, _) = time_rebuilds(&pos, &radius, spec.skin, 1, reps);
    let per_pair = (t_two / pairs as f64) / (t_uni / pairs_uni as f64);
    // Both searches find the same pairs (in the cloud's own numbering).
    let (mut two, mut one) = (VerletSearch::new(spec.skin), VerletSearch::new(spec.skin));
    one.set_max_levels(1);
    two.rebuild(&pos, &radius);
    one.rebuild(&pos, &radius);
    let same = two.list() == one.list() && two.grid().n_levels() == 2;
    let ms = |t: f64| 1e3 * t;
    let c = &mut ctx.checks;
    c.metric("per_pair_cost_vs_uniform", per_pair, "-", "issue 4: within its limit of a uniform cloud");
    c.metric("speedup_vs_single_grid", t_one / t_two, "-", "issue 4: against a single grid");
    c.metric("two_level_equals_single_grid", f64::from(u8::from(same)), "-", "same list, 2 levels");
    c.metric("rebuild_two_level", ms(t_two), "ms", "fastest of reps, cell-sorted");
    c.metric("rebuild_single_grid", ms(t_one), "ms", "fastest of reps, cell-sorted");
    c.metric("rebuild_uniform", ms(t_uni), "ms", "fastest of reps, cell-sorted");
    c.metric("entries_per_particle", pairs as f64 / pos.len() as f64, "-", "two-scale cloud");
    // MIPPS here: particle-rebuilds per second of the two-level search.
    eprintln!("   {}: built and timed in {:.1} s", ctx.name, t0.elapsed().as_secs_f64());
    ctx.row(V::DIM, pos.len(), reps, t_two * reps as f64)
}
