//! dam_break_2d: the surge front of a collapsing column against Martin & Moyce (1952),
//! with colour-gradient shifting off and on.

use ditch_case::{Case, RunOutcome};
use ditch_io::plot::{Series, plot_series};
use ditch_sph::Regularization;

use crate::Mode;
use crate::analysis::{interp, slope};
use crate::suite::{Ctx, Output, col, go};

/// What a front comparison gives: raw RMS, RMS after the best time shift, that shift,
/// the front-speed error, and the front Z(T) in Martin & Moyce's variables.
struct Front {
    raw: f64,
    shifted: f64,
    shift: f64,
    speed_error: f64,
    tt: Vec<f64>,
    z: Vec<f64>,
}

/// The study: the experiment's (T, Z), the shifts searched [T] and the window of the
/// front speed [T].
struct Study<'a> {
    te: &'a [f64],
    ze: &'a [f64],
    shifts: &'a [f64],
    speed_window: &'a [f64],
}

/// The surge front of a run against the experiment.
fn front(case: &Case, o: &RunOutcome, s: &Study) -> anyhow::Result<Front> {
    let a = case.blocks[0].max[0];
    let scale = (2.0 * case.gravity / a).sqrt();
    let tt: Vec<f64> = col(o, "t")?.iter().map(|t| t * scale).collect();
    // The front is the foremost particle centre plus half a spacing.
    let z: Vec<f64> = col(o, "x_max")?.iter().map(|x| (x + 0.5 * case.dx) / a).collect();
    let (te, ze) = (s.te, s.ze);
    let rms = |shift: f64| {
        let e: f64 = te.iter().zip(ze).map(|(&t, &ze)| (interp(&tt, &z, t - shift) - ze).powi(2)).sum();
        (e / te.len() as f64).sqrt()
    };
    let raw = rms(0.0);
    let (mut shifted, mut shift) = (f64::INFINITY, 0.0);
    let (lo, hi, step) = (s.shifts[0], s.shifts[1], s.shifts[2]);
    for k in 0..=((hi - lo) / step).round() as usize {
        let d = lo + k as f64 * step;
        let r = rms(d);
        if r < shifted {
            (shifted, shift) = (r, d);
        }
    }
    let (w0, w1) = (s.speed_window[0], s.speed_window[1]);
    let mid: Vec<(f64, f64)> =
        te.iter().zip(ze).filter(|(t, _)| **t >= w0 && **t <= w1).map(|(t, z)| (*t, *z)).collect();
    let (mt, mz): (Vec<f64>, Vec<f64>) = mid.iter().copied().unzip();
    let sph_z: Vec<f64> = mt.iter().map(|&t| interp(&tt, &z, t - shift)).collect();
    let speed_error = (slope(&mt, &sph_z) / slope(&mt, &mz) - 1.0).abs();
    Ok(Front { raw, shifted, shift, speed_error, tt, z })
}

/// RMS of p minus its kernel-smoothed value over the particles of the last snapshot [Pa].
pub fn pressure_noise(o: &RunOutcome) -> f64 {
    let s = o.snapshots.last().expect("a snapshot was asked for");
    (s.p.iter().zip(&s.p_smooth).map(|(p, q)| (p - q).powi(2)).sum::<f64>() / s.p.len().max(1) as f64).sqrt()
}

/// dam_break_2d.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let mut case = ctx.case()?;
    if ctx.mode == Mode::Full {
        case.dx *= 0.5;
    }
    let refs = ditch_io::history::read_csv(&ctx.reference("martin_moyce_1952_n2_2.csv"))?;
    let (shifts, speed_window) = (ctx.checks.params("shift_search")?, ctx.checks.params("speed_window")?);
    let study = Study { te: refs.require("T")?, ze: refs.require("Z")?, shifts, speed_window };
    let o = go(&case, None, vec![case.t_end])?;
    let f = front(&case, &o, &study)?;
    plot(ctx, &f, &study)?;
    // the same run with colour-gradient shifting during the run (issue 4)
    let cgs_params = ctx.checks.params("cgs")?;
    let mut cgs = case.clone();
    cgs.fluid.regularization =
        Regularization::Cgs { alpha: cgs_params[0], every: cgs_params[1] as u64, surface: cgs_params[2] };
    let oc = go(&cgs, None, vec![case.t_end])?;
    let fc = front(&cgs, &oc, &study)?;
    let c = &mut ctx.checks;
    let r = "Martin & Moyce 1952, n^2=2";
    c.metric("front_rms_error_raw", f.raw, "x/a", r);
    c.metric("front_rms_error_shifted", f.shifted, "x/a", r);
    c.metric("best_time_shift", f.shift, "T", "gate-opening delay, searched");
    c.metric("front_speed_error", f.speed_error, "-", r);
    c.metric("mipps", o.mipps(), "MIPPS", "issue 2 floor, 2 threads");
    c.metric("pressure_noise", pressure_noise(&o), "Pa", "RMS of p - Shepard(p) at the end");
    let with = "CGS (params cgs: alpha, every, surface)";
    c.metric("front_rms_error_raw_cgs", fc.raw, "x/a", with);
    c.metric("front_rms_error_shifted_cgs", fc.shifted, "x/a", with);
    c.metric("front_speed_error_cgs", fc.speed_error, "-", with);
    c.metric("pressure_noise_cgs", pressure_noise(&oc), "Pa", "RMS of p - Shepard(p) at the end");
    Ok(ctx.row_of(&case, &o)?.into())
}

/// target/validation/dam_break_2d_front.png: the front, raw and shifted, on the experiment.
fn plot(ctx: &Ctx, f: &Front, s: &Study) -> anyhow::Result<()> {
    let shifted: Vec<f64> = f.tt.iter().map(|t| t + f.shift).collect();
    let path = ctx.root.join("target/validation/dam_break_2d_front.png");
    std::fs::create_dir_all(path.parent().expect("a folder"))?;
    plot_series(
        &path,
        "Dam break n^2 = 2: surge front",
        "T = t (2g/a)^1/2 [-]",
        "Z = x/a [-]",
        &[Series::new("ditch", &f.tt, &f.z), Series::new("ditch, shifted by dT", &shifted, &f.z)],
        Some(&Series::new("Martin & Moyce 1952", s.te, s.ze)),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A front that runs at the experiment's speed passes; one 20 % fast fails the
    /// speed error, one 0.5 T ahead fails the raw RMS but not the shifted one.
    #[test]
    fn the_front_metrics_fail_a_wrong_front() {
        let text = r#"(dim: 2, dx: 0.005, t_end: 0.2, water: (rho0: 1000.0, c0: 20.0, gamma: 7.0, p0: 0.0, p_min: -1e4),
            blocks: [(min: [0.0, 0.0], max: [0.05715, 0.1143])])"#;
        let case = Case::parse(std::path::Path::new("c.ron"), text).unwrap();
        let (a, dx): (f64, f64) = (0.05715, 0.005);
        let scale = (2.0 * 9.81 / a).sqrt();
        let te: Vec<f64> = (0..10).map(|k| 0.4 + 0.3 * k as f64).collect();
        let ze: Vec<f64> = te.iter().map(|t| 1.0 + 0.6 * t).collect();
        let study = Study { te: &te, ze: &ze, shifts: &[0.0, 0.6, 0.01], speed_window: &[1.4, 2.9] };
        let run = |speed: f64, lead: f64| {
            let t: Vec<f64> = (0..400).map(|k| k as f64 * 1e-3).collect();
            let x: Vec<Vec<f64>> =
                t.iter().map(|t| vec![*t, a * (1.0 + speed * 0.6 * (t * scale + lead)) - 0.5 * dx]).collect();
            crate::suite::outcome(&["t", "x_max"], x)
        };
        let exact = front(&case, &run(1.0, 0.0), &study).unwrap();
        assert!(exact.raw < 1e-3 && exact.speed_error < 1e-3, "{} {}", exact.raw, exact.speed_error);
        let fast = front(&case, &run(1.2, 0.0), &study).unwrap();
        assert!(fast.speed_error > 0.15, "{}", fast.speed_error);
        let ahead = front(&case, &run(1.0, 0.5), &study).unwrap();
        let (raw, shifted, shift) = (ahead.raw, ahead.shifted, ahead.shift);
        assert!(raw > 0.25 && shifted < 0.03 && (shift - 0.5).abs() < 0.02, "{raw} {shifted} {shift}");
    }
}
