//! Adaptive Dormand–Prince 5(4) integration with dense output and located events.
//!
//! Generic over a fixed-size state `[f64; N]`; it knows nothing about balloons. Coefficients and the
//! continuous extension are those of Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5 and §II.6
//! (code `dopri5`). Events are zero crossings of user functions g(t, y), located by the Illinois
//! variant of regula falsi on the dense output, so that discontinuities are met exactly and the caller
//! can restart integration on the far side.

// Index loops over several state arrays at once read more plainly than zipped iterators here.
#![allow(clippy::needless_range_loop)]

use crate::numerics::{FixedPower, LazyFixedPower};
use std::ops::ControlFlow;

/// err^(−1/5) of the step-size controller (order 4 + 1), tabulated (`numerics`).
static STEP_FACTOR_POWER: LazyFixedPower = LazyFixedPower::new(|| FixedPower::new(-0.2));

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Error tolerances: a step is accepted when every component's error is below
/// `atol[i] + rtol |y[i]|` in the root-mean-square sense.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances<const N: usize> {
    pub rtol: f64,
    pub atol: [f64; N],
}

impl<const N: usize> Tolerances<N> {
    /// The same tolerances scaled by `factor` (0.1 = ten times tighter).
    pub fn scaled(&self, factor: f64) -> Self {
        let mut atol = self.atol;
        atol.iter_mut().for_each(|a| *a *= factor);
        Self { rtol: self.rtol * factor, atol }
    }
}

/// Step-size limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepLimits {
    pub initial_s: f64,
    pub max_s: f64,
    pub min_s: f64,
    /// Upper bound on accepted + rejected steps in one call.
    pub max_steps: usize,
}

/// Which zero crossings count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// g goes from negative to non-negative.
    Rising,
    /// g goes from positive to non-positive.
    Falling,
}

/// An event function g(t, y); its zero crossings are located.
pub type EventFn<'a, const N: usize> = Box<dyn Fn(f64, &[f64; N]) -> f64 + 'a>;

/// A zero crossing to stop at, with a tag that tells the caller what it was.
pub struct Event<'a, const N: usize, T = ()> {
    pub g: EventFn<'a, N>,
    pub direction: Direction,
    pub tag: T,
}

/// Integration settings: error tolerances and step limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings<const N: usize> {
    pub tolerances: Tolerances<N>,
    pub limits: StepLimits,
}

/// One accepted step with its continuous extension.
pub struct DenseStep<const N: usize> {
    pub t0: f64,
    pub h: f64,
    pub y0: [f64; N],
    r2: [f64; N],
    r3: [f64; N],
    r4: [f64; N],
    r5: [f64; N],
}

impl<const N: usize> DenseStep<N> {
    /// The interpolated state at `t` in [t0, t0 + h] (4th-order continuous extension).
    pub fn eval(&self, t: f64) -> [f64; N] {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let mut y = [0.0; N];
        for i in 0..N {
            y[i] = self.y0[i] + th * (self.r2[i] + th1 * (self.r3[i] + th * (self.r4[i] + th1 * self.r5[i])));
        }
        y
    }
}

/// Why an integration call returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// Reached the requested end time.
    EndTime,
    /// Event `index` crossed zero.
    Event(usize),
    /// Stopped at the time the observer asked for (within the step it was shown).
    Observer,
}

/// Result of one integration call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome<const N: usize> {
    pub t: f64,
    pub y: [f64; N],
    pub stop: Stop,
    /// A step size to start the next call with.
    pub next_step_s: f64,
    pub accepted_steps: usize,
    pub rejected_steps: usize,
    pub rhs_evaluations: usize,
}

/// Integration failures (these are not physical outcomes; they mean a tolerance or step limit was
/// set too tight, or the model produced non-finite derivatives).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IntegrationError {
    #[error("step size fell below {min_s} s at t = {t} s (the problem is too stiff for the tolerance)")]
    StepTooSmall { t: f64, min_s: f64 },
    #[error("more than {max_steps} steps before t = {t} s")]
    TooManySteps { t: f64, max_steps: usize },
    #[error("the right-hand side is not finite at t = {t} s")]
    NotFinite { t: f64 },
}

fn lin<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for &(c, k) in terms {
        if c != 0.0 {
            for i in 0..N {
                out[i] += h * c * k[i];
            }
        }
    }
    out
}

/// Locates the crossing of an event inside a step (Illinois method on the dense output). Invariant:
/// `ta` is on the side before the crossing and `tb` on the side after it, as `direction` defines them;
/// `tb` is returned, so the event condition holds at the returned state. Converges to ~1e-7 s.
fn locate<const N: usize, T>(
    ev: &Event<'_, N, T>,
    step: &DenseStep<N>,
    mut ta: f64,
    mut ga: f64,
    mut tb: f64,
    mut gb: f64,
) -> f64 {
    let after = |g: f64| match ev.direction {
        Direction::Rising => g >= 0.0,
        Direction::Falling => g <= 0.0,
    };
    let mut last_moved_b: Option<bool> = None;
    for _ in 0..200 {
        if tb - ta <= 1e-7 * (1.0 + tb.abs() * 1e-9) {
            break;
        }
        let secant = (ta * gb - tb * ga) / (gb - ga);
        let tc = if secant.is_finite() && secant > ta && secant < tb { secant } else { 0.5 * (ta + tb) };
        let gc = (ev.g)(tc, &step.eval(tc));
        if after(gc) {
            tb = tc;
            gb = gc;
            if last_moved_b == Some(true) {
                ga *= 0.5;
            }
            last_moved_b = Some(true);
        } else {
            ta = tc;
            ga = gc;
            if last_moved_b == Some(false) {
                gb *= 0.5;
            }
            last_moved_b = Some(false);
        }
    }
    tb
}

fn crossed(direction: Direction, before: f64, after: f64) -> bool {
    match direction {
        Direction::Rising => before < 0.0 && after >= 0.0,
        Direction::Falling => before > 0.0 && after <= 0.0,
    }
}

/// Integrates dy/dt = f(t, y) from (t0, y0) until `t_end` or the first event crossing, whichever
/// comes first. `observer` sees every accepted step together with the time up to which it is valid,
/// and may end the integration at a time tb within that step by returning `ControlFlow::Break(tb)`
/// (the state there is the step's dense output); an event in the same step comes first unless tb is
/// earlier. `Stop::Event(j)` names `events[j]`.
pub fn integrate<const N: usize, T, F, O>(
    mut f: F,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    events: &[Event<'_, N, T>],
    settings: &Settings<N>,
    mut observer: O,
) -> Result<Outcome<N>, IntegrationError>
where
    F: FnMut(f64, &[f64; N]) -> [f64; N],
    O: FnMut(&DenseStep<N>, f64) -> ControlFlow<f64>,
{
    let (tol, limits) = (&settings.tolerances, &settings.limits);
    let mut t = t0;
    let mut y = y0;
    let mut k1 = f(t, &y);
    let mut nfev = 1;
    if k1.iter().any(|v| !v.is_finite()) {
        return Err(IntegrationError::NotFinite { t });
    }
    let mut g_prev: Vec<f64> = events.iter().map(|e| (e.g)(t, &y)).collect();
    let mut g_new: Vec<f64> = Vec::with_capacity(events.len());
    let mut h = limits.initial_s.min(limits.max_s).max(limits.min_s);
    let (mut accepted, mut rejected) = (0usize, 0usize);
    if t_end <= t {
        return Ok(Outcome {
            t,
            y,
            stop: Stop::EndTime,
            next_step_s: h,
            accepted_steps: 0,
            rejected_steps: 0,
            rhs_evaluations: nfev,
        });
    }
    let mut last_rejected = false;
    loop {
        if accepted + rejected >= limits.max_steps {
            return Err(IntegrationError::TooManySteps { t, max_steps: limits.max_steps });
        }
        let final_step = t + h >= t_end;
        let h_try = if final_step { t_end - t } else { h };
        let k2 = f(t + C2 * h_try, &lin(&y, h_try, &[(A21, &k1)]));
        let k3 = f(t + C3 * h_try, &lin(&y, h_try, &[(A31, &k1), (A32, &k2)]));
        let k4 = f(t + C4 * h_try, &lin(&y, h_try, &[(A41, &k1), (A42, &k2), (A43, &k3)]));
        let k5 = f(t + C5 * h_try, &lin(&y, h_try, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]));
        let k6 = f(t + h_try, &lin(&y, h_try, &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)]));
        let y1 = lin(&y, h_try, &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)]);
        let k7 = f(t + h_try, &y1);
        nfev += 6;
        let mut err2 = 0.0;
        let mut finite = y1.iter().all(|v| v.is_finite()) && k7.iter().all(|v| v.is_finite());
        for i in 0..N {
            let e = h_try * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = tol.atol[i] + tol.rtol * y[i].abs().max(y1[i].abs());
            err2 += (e / sc).powi(2);
        }
        let err = (err2 / N as f64).sqrt();
        finite &= err.is_finite();
        if !finite || err > 1.0 {
            rejected += 1;
            let fac = if finite { (0.9 * STEP_FACTOR_POWER.at(err)).clamp(0.1, 0.9) } else { 0.25 };
            h = h_try * fac;
            last_rejected = true;
            if h < limits.min_s {
                if !finite {
                    return Err(IntegrationError::NotFinite { t });
                }
                return Err(IntegrationError::StepTooSmall { t, min_s: limits.min_s });
            }
            continue;
        }
        accepted += 1;
        // Dense output coefficients.
        let mut r2 = [0.0; N];
        let mut r3 = [0.0; N];
        let mut r4 = [0.0; N];
        let mut r5 = [0.0; N];
        for i in 0..N {
            let ydiff = y1[i] - y[i];
            let bspl = h_try * k1[i] - ydiff;
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = ydiff - h_try * k7[i] - bspl;
            r5[i] = h_try * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        let step = DenseStep { t0: t, h: h_try, y0: y, r2, r3, r4, r5 };
        let t1 = t + h_try;
        // Earliest event crossing in this step.
        let mut first: Option<(usize, f64)> = None;
        g_new.clear();
        for (j, ev) in events.iter().enumerate() {
            let g1 = (ev.g)(t1, &y1);
            g_new.push(g1);
            if crossed(ev.direction, g_prev[j], g1) {
                let tc = locate(ev, &step, t, g_prev[j], t1, g1);
                if first.is_none_or(|(_, tf)| tc < tf) {
                    first = Some((j, tc));
                }
            }
        }
        let mut fac = if err > 0.0 { (0.9 * STEP_FACTOR_POWER.at(err)).clamp(0.2, 5.0) } else { 5.0 };
        if last_rejected {
            fac = fac.min(1.0);
        }
        last_rejected = false;
        let h_next = (h_try * fac).min(limits.max_s);
        let stopped = |t: f64, y: [f64; N], stop: Stop, next_step_s: f64| Outcome {
            t,
            y,
            stop,
            next_step_s,
            accepted_steps: accepted,
            rejected_steps: rejected,
            rhs_evaluations: nfev,
        };
        if let Some((j, tc)) = first {
            // The event ends the call, unless the observer stops it earlier. `locate` returns the
            // after-side end of a bracket up to 1e-7 s wide, so at an observer time just before tc
            // the event may already have crossed: then it is the event, at tb (else the next call
            // would start past the crossing and never see it).
            if let ControlFlow::Break(tb) = observer(&step, tc) {
                if tb < tc {
                    let yb = step.eval(tb);
                    let stop = if crossed(events[j].direction, g_prev[j], (events[j].g)(tb, &yb)) {
                        Stop::Event(j)
                    } else {
                        Stop::Observer
                    };
                    return Ok(stopped(tb, yb, stop, h_try.max(limits.min_s)));
                }
            }
            return Ok(stopped(tc, step.eval(tc), Stop::Event(j), h_try.max(limits.min_s)));
        }
        if let ControlFlow::Break(tb) = observer(&step, t1) {
            if tb < t1 {
                return Ok(stopped(tb, step.eval(tb), Stop::Observer, h_try.max(limits.min_s)));
            }
            if !final_step {
                return Ok(stopped(t1, y1, Stop::Observer, h_next));
            }
        }
        t = t1;
        y = y1;
        k1 = k7;
        std::mem::swap(&mut g_prev, &mut g_new);
        if final_step {
            return Ok(stopped(t, y, Stop::EndTime, if h_try < h { h } else { h_next }));
        }
        h = h_next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tol1(rtol: f64, atol: f64) -> Tolerances<1> {
        Tolerances { rtol, atol: [atol] }
    }
    fn no_events<const N: usize>() -> Vec<Event<'static, N>> {
        Vec::new()
    }
    const LIMITS: StepLimits = StepLimits { initial_s: 0.01, max_s: 1.0, min_s: 1e-12, max_steps: 100_000 };

    #[test]
    fn exponential_decay_matches_analytic_solution() {
        // y' = −y, y(0) = 1 → y(t) = e^(−t) (analytic).
        let out = integrate(
            |_, y| [-y[0]],
            0.0,
            [1.0],
            5.0,
            &no_events(),
            &Settings { tolerances: tol1(1e-10, 1e-12), limits: LIMITS },
            |_, _| ControlFlow::Continue(()),
        )
        .unwrap();
        assert_eq!(out.stop, Stop::EndTime);
        assert!((out.t - 5.0).abs() < 1e-12);
        assert!((out.y[0] - (-5.0f64).exp()).abs() < 1e-9);
    }

    #[test]
    fn fifth_order_convergence() {
        // Halving the tolerance by 2^5 should shrink the error by roughly 2^5 for a 5th-order method
        // (error ∝ tol at fixed order); we only assert monotone tightening by a clear factor.
        let err = |tol: f64| {
            let out = integrate(
                |t, y| [y[0] * t.cos()],
                0.0,
                [1.0],
                10.0,
                &no_events(),
                &Settings { tolerances: tol1(tol, tol), limits: LIMITS },
                |_, _| ControlFlow::Continue(()),
            )
            .unwrap();
            // y = exp(sin t) (analytic)
            (out.y[0] - 10f64.sin().exp()).abs()
        };
        let (e1, e2) = (err(1e-6), err(1e-9));
        assert!(e2 < e1 / 100.0, "e1 {e1}, e2 {e2}");
    }

    #[test]
    fn dense_output_is_accurate_between_steps() {
        // Harmonic oscillator y'' = −y; check the interpolant at mid-step against cos t.
        let mut worst: f64 = 0.0;
        integrate(
            |_, y| [y[1], -y[0]],
            0.0,
            [1.0, 0.0],
            20.0,
            &no_events(),
            &Settings { tolerances: Tolerances { rtol: 1e-10, atol: [1e-12; 2] }, limits: LIMITS },
            |s, _| {
                let tm = s.t0 + 0.37 * s.h;
                worst = worst.max((s.eval(tm)[0] - tm.cos()).abs());
                ControlFlow::Continue(())
            },
        )
        .unwrap();
        assert!(worst < 1e-8, "worst interpolation error {worst}");
    }

    #[test]
    fn event_is_located_in_time() {
        // Free fall from 100 m: z = 100 − g t²/2 hits 0 at t = √(200/g) (analytic).
        let g = 9.81;
        let ev = Event { g: Box::new(|_, y: &[f64; 2]| y[0]), direction: Direction::Falling, tag: () };
        let out = integrate(
            |_, y| [y[1], -g],
            0.0,
            [100.0, 0.0],
            100.0,
            &[ev],
            &Settings {
                tolerances: Tolerances { rtol: 1e-9, atol: [1e-9; 2] },
                limits: StepLimits { max_s: 100.0, ..LIMITS },
            },
            |_, _| ControlFlow::Continue(()),
        )
        .unwrap();
        assert_eq!(out.stop, Stop::Event(0));
        assert!((out.t - (200.0 / g).sqrt()).abs() < 1e-5, "t = {}", out.t);
        assert!(out.y[0].abs() < 1e-4);
    }

    #[test]
    fn located_state_is_past_a_discontinuous_event() {
        // g jumps from −1 to +1 at t = 0.5 (no secant information at all): the locator must bisect to
        // the jump and return a time on the far side of it.
        let ev = Event {
            g: Box::new(|t, _: &[f64; 1]| if t < 0.5 { -1.0 } else { 1.0 }),
            direction: Direction::Rising,
            tag: (),
        };
        let out = integrate(
            |_, _| [1.0],
            0.0,
            [0.0],
            10.0,
            &[ev],
            &Settings { tolerances: tol1(1e-9, 1e-9), limits: StepLimits { max_s: 5.0, ..LIMITS } },
            |_, _| ControlFlow::Continue(()),
        )
        .unwrap();
        assert_eq!(out.stop, Stop::Event(0));
        assert!(out.t >= 0.5 && out.t - 0.5 < 1e-6, "t = {}", out.t);
        // An event function that is exactly zero at the step end still counts as crossed (g ≥ 0).
        let ev = Event { g: Box::new(|t, _: &[f64; 1]| t - 2.0), direction: Direction::Rising, tag: () };
        let out = integrate(
            |_, _| [1.0],
            0.0,
            [0.0],
            10.0,
            &[ev],
            &Settings { tolerances: tol1(1e-9, 1e-9), limits: StepLimits { max_s: 1.0, initial_s: 1.0, ..LIMITS } },
            |_, _| ControlFlow::Continue(()),
        )
        .unwrap();
        assert_eq!(out.stop, Stop::Event(0));
        assert!((out.t - 2.0).abs() < 1e-9);
    }

    #[test]
    fn observer_stops_and_their_order_with_events() {
        // y' = −1 from y(0) = 1; the event is a switch at t = 1 (g = 1 before, −1 from then on), which
        // `locate` brackets by bisection to 1e-7 s and returns the after side of: a time a little
        // past 1 s. Steps of up to 0.8 s.
        let run = |stop_at: f64| {
            let ev = Event {
                g: Box::new(|t, _: &[f64; 1]| if t < 1.0 { 1.0 } else { -1.0 }),
                direction: Direction::Falling,
                tag: (),
            };
            integrate(
                |_, _| [-1.0],
                0.0,
                [1.0],
                3.0,
                &[ev],
                &Settings { tolerances: tol1(1e-9, 1e-9), limits: StepLimits { max_s: 0.8, ..LIMITS } },
                |_, t_stop| if t_stop >= stop_at { ControlFlow::Break(stop_at) } else { ControlFlow::Continue(()) },
            )
            .unwrap()
        };
        // A stop asked for before the crossing: there, with the state of the dense output.
        let out = run(0.9);
        assert_eq!(out.stop, Stop::Observer);
        assert_eq!(out.t, 0.9);
        assert!((out.y[0] - 0.1).abs() < 1e-12);
        // Just past the crossing but before the located time (which lies up to 1e-7 s after it): the
        // event, so that the next call does not start past a crossing it would never see.
        let out = run(1.0 + 1e-9);
        assert_eq!(out.stop, Stop::Event(0));
        assert!((out.t - 1.0).abs() < 1e-7);
        // After the crossing: the event, where it was located.
        let out = run(1.5);
        assert_eq!(out.stop, Stop::Event(0));
        assert!((out.t - 1.0).abs() < 1e-7);
    }

    #[test]
    fn direction_filters_crossings() {
        // sin t rises through zero at 2π, falls at π; a Rising event must skip π.
        let ev = Event { g: Box::new(|_, y: &[f64; 2]| y[0]), direction: Direction::Rising, tag: () };
        let out = integrate(
            |_, y| [y[1], -y[0]],
            0.0,
            [1e-3f64.sin(), 1e-3f64.cos()],
            20.0,
            &[ev],
            &Settings { tolerances: Tolerances { rtol: 1e-10, atol: [1e-12; 2] }, limits: LIMITS },
            |_, _| ControlFlow::Continue(()),
        )
        .unwrap();
        assert!((out.t - (2.0 * std::f64::consts::PI - 1e-3)).abs() < 1e-5, "t = {}", out.t);
    }
}
