//! thin_shell_hold (issue 13): a 0.8 mm aluminium plate clamped round its edges, driven
//! flat into water at 10 m/s and pulled back out. What must hold: no particle ends behind
//! the shell, and the water's work on it balances its energies in the frame of its
//! moving supports; its plastic strain and deflection are reported.

use anyhow::Context;
use ditch_case::Case;
use ditch_fe::VelocityHistory;

use crate::Mode;
use crate::analysis::{convergence, last};
use crate::cases::energy::supports_frame_error;
use crate::cases::refined_plate;
use crate::suite::{Ctx, Output, col, go};

/// The velocity histories (x, y, z) of the first support of part `p` with a motion.
fn support_motion(case: &Case, p: &str) -> anyhow::Result<[VelocityHistory; 3]> {
    let st = case.structures.iter().find(|s| s.name == p).with_context(|| format!("no part {p}"))?;
    let sup = st.supports.iter().find(|s| s.motion.is_some()).context("no support with a motion")?;
    let h = |a: usize| sup.history(a).context("a motion")?.map_err(anyhow::Error::from);
    Ok([h(0)?, h(1)?, h(2)?])
}

/// thin_shell_hold at each level of refinement.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let case = ctx.case()?;
    let h = support_motion(&case, "plate")?;
    let frame = |t: f64| [h[0].at(t), h[1].at(t), h[2].at(t)];
    let levels = ctx.checks.params(if ctx.mode == Mode::Quick { "quick_levels" } else { "full_levels" })?.to_vec();
    let (mut first, mut plastic) = (None, Vec::new());
    for &f in &levels {
        let c = refined_plate(&case, f)?;
        let o = go(&c, None, vec![])?;
        let at = format!("_dx{:.1}mm", c.dx * 1e3).replace(".0mm", "mm");
        let (t, fz) = (col(&o, "t")?, col(&o, "plate_Fz")?);
        let set: Vec<f64> = col(&o, "centre_uz")?.iter().zip(col(&o, "edge_uz")?).map(|(m, e)| m - e).collect();
        let contact_end = t.iter().zip(&fz).filter(|(_, f)| **f != 0.0).map(|(t, _)| *t).fold(0.0, f64::max);
        let k = &mut ctx.checks;
        k.metric(&format!("crossings{at}"), last(&col(&o, "plate_crossings")?), "-", "particles behind the shell");
        k.metric(
            &format!("energy_balance_error{at}"),
            supports_frame_error(&o, "plate", &frame, case.gravity)?,
            "-",
            "contact work in the moving supports' frame",
        );
        k.metric(&format!("plastic_strain_max{at}"), last(&col(&o, "plate_plastic_strain_max")?), "-", "largest");
        k.metric(&format!("plastic_strain_edge{at}"), last(&col(&o, "edge_plastic_strain")?), "-", "clamped edge, mid");
        k.metric(&format!("plastic_strain_centre{at}"), last(&col(&o, "centre_plastic_strain")?), "-", "centre");
        plastic.push(last(&col(&o, "plate_plastic")?));
        k.metric(&format!("plastic_dissipation{at}"), plastic[plastic.len() - 1], "J", "quarter plate");
        let peak = set.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        k.metric(&format!("peak_deflection{at}"), peak * 1e3, "mm", "centre against the clamped edge");
        k.metric(&format!("permanent_set{at}"), last(&set) * 1e3, "mm", "centre against the edge, at the end");
        k.metric(&format!("peak_contact_force{at}"), fz.iter().fold(0.0, |m: f64, f| m.max(*f)), "N", "quarter plate");
        k.metric(&format!("last_contact{at}"), contact_end * 1e3, "ms", "pulled out after");
        k.metric(&format!("wall_time{at}"), o.wall_s, "s", "2 threads");
        first.get_or_insert((c, o));
    }
    if let [p0, p1, p2] = plastic[..] {
        let (ratio, order) = convergence([p0, p1, p2]);
        ctx.checks.metric("plastic_dissipation_convergence_ratio", ratio, "-", "successive changes");
        ctx.checks.metric("plastic_dissipation_observed_order", order, "-", "Richardson");
    }
    let (c, o) = first.context("no levels")?;
    Ok(ctx.row_of(&c, &o)?.into())
}
