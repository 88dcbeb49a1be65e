//! Decisions: turns a strategy into rules that fire on time or altitude triggers and set the valve
//! and the ballast gate. The physics never decides; the simulator asks this module what to watch for
//! and tells it what happened.
//!
//! Open-loop strategies (`paper`, `timed`) are plans that assume ideal sensing: the simulator locates
//! their float and altitude crossings exactly. A closed-loop strategy is a flight computer that sees
//! only measurements ([`Measurement`]): it estimates the state (`control::estimation`), detects
//! float and its altitude triggers on the estimate at its sample instants, runs the ballast law and
//! the valve and termination rules there, and what it decides takes effect one latency later. Its
//! time triggers (after launch, after its own float detection) fire on its clock.

use crate::control::closed_loop::{reference_speed_m_s, Command, Hopper, LiftBias, PiLaw};
use crate::control::estimation::{Estimate, StateEstimator};
use crate::control::measurement::Measurement;
use crate::control::predictor::Predictor;
use crate::control::strategy::{
    AltitudeTrigger, ClosedLoop, DescentStart, Estimator, Strategy, TerminationRule, Trigger, ValveAction, ValveRule,
};
use crate::environment::airspace::Airspace;
use crate::environment::earth;

/// What a rule does when it fires.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Action {
    OpenValve,
    CloseValve,
    /// Open the ballast gate at this rate (kg/s); 0 closes it.
    SetBallastRate(f64),
    /// A closed-loop strategy's ballast law starts.
    StartBallastLaw,
    /// Cut-down: the payload separates and descends under its parachute.
    Terminate,
}

/// When a rule fires.
#[derive(Debug, Clone, Copy, PartialEq)]
enum When {
    At(Trigger),
    /// This many seconds after the rule was armed (its predecessor fired).
    AfterArmed(f64),
}

#[derive(Debug, Clone, PartialEq)]
struct Rule {
    when: When,
    action: Action,
    /// The rule is armed when this rule has fired (root rules are armed at launch).
    after: Option<usize>,
    armed_at_s: Option<f64>,
    fired_at_s: Option<f64>,
    /// A flight computer decided it (on an estimate) and its firing waits for the latency.
    queued: bool,
}

impl Rule {
    fn pending(&self) -> bool {
        self.armed_at_s.is_some() && self.fired_at_s.is_none()
    }
}

/// The control state machine of one flight.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    rules: Vec<Rule>,
    valve_open: bool,
    ballast_rate_kg_s: f64,
    /// A closed-loop strategy's flight computer.
    computer: Option<Box<FlightComputer>>,
    /// When the valve last changed state, s after launch.
    valve_changed_s: f64,
    terminated: bool,
}

/// What a flight computer has decided and not yet done.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Queued {
    Command(Command),
    /// Fire this rule (its trigger was met on an estimate).
    Rule(usize),
}

/// A closed-loop strategy's flight computer: estimation, the law, the rules evaluated on the
/// estimate, the queue of its decisions waiting for the latency.
#[derive(Debug, Clone, PartialEq)]
struct FlightComputer {
    spec: ClosedLoop,
    /// The launch point, degrees (a fact of the flight, not a measurement).
    launch_deg: (f64, f64),
    airspaces: Vec<Option<Airspace>>,
    estimator: StateEstimator,
    /// The next sample instant, s after launch.
    next_sample_s: f64,
    law: PiLaw,
    bias: Option<LiftBias>,
    hopper: Hopper,
    /// Set when the ballast law starts (by its trigger).
    law_started: bool,
    /// Lowest estimated altitude since the law started, m.
    lowest_m: f64,
    /// Last rate command produced (to skip repeating it).
    last_rate: f64,
    /// A valve-rule close is queued (not yet applied).
    close_pending: bool,
    terminate_pending: bool,
    /// Float as the flight computer detects it: the first sample whose estimated vertical speed is
    /// not positive after it has seen the balloon climb.
    float_detected_s: Option<f64>,
    climbing_seen: bool,
    /// The ground under the last measured position by the flight computer's terrain model, m
    /// (heights above ground are estimated altitudes minus this; held through dropouts).
    ground_m: f64,
    /// Decisions waiting for their time (time they take effect, what), in the order made.
    queue: Vec<(f64, Queued)>,
    /// Commands that took effect since the model was last brought up to date.
    applied: Vec<(f64, Command)>,
    /// The model is being kept on the estimate (from the first valve opening, the law's start or the
    /// first landing check on).
    tracking: bool,
    watch: Option<LandingWatch>,
}

/// The position-aware descent start of a flight computer.
#[derive(Debug, Clone, PartialEq)]
struct LandingWatch {
    spec: DescentStart,
    /// The rule that opens the valve (its own trigger is the latest time).
    rule: usize,
    /// Checks start this long after float, s.
    earliest_after_float_s: f64,
    /// The descent the landing is predicted for (exact sensing, no latency, no cut-down).
    plan: ClosedLoop,
    last_check_s: Option<f64>,
    last_distance_km: Option<f64>,
}

/// A climb faster than this on the estimate arms float detection, m/s.
const FLOAT_CLIMB_M_S: f64 = 1.0;

/// The rules of one valve opening: open at its trigger, close at its own trigger or after its
/// duration. A strategy file always has one of the two (validated); a strategy built in code without
/// either leaves the valve open until touchdown. Returns the opening rule's index.
fn push_valve(push: &mut impl FnMut(When, Action, Option<usize>) -> usize, a: &ValveAction, open: Trigger) -> usize {
    let open = push(When::At(open), Action::OpenValve, None);
    let close = match (a.close, a.duration_s) {
        (Some(t), _) => Some(When::At(t)),
        (None, Some(d)) => Some(When::AfterArmed(d)),
        (None, None) => None,
    };
    if let Some(close) = close {
        push(close, Action::CloseValve, Some(open));
    }
    open
}

/// The descent a landing check predicts: the strategy's valve closing, ballast start and reference,
/// flown with exact sensing, no latency, the PI law's gains without prediction, no cut-down.
fn landing_plan(c: &ClosedLoop) -> ClosedLoop {
    let mut p = c.clone();
    p.seed = 0;
    p.valve.truncate(1);
    p.valve_rules.clear();
    p.law.predictive = None;
    p.sensing.altitude_noise_m = 0.0;
    p.sensing.vertical_speed_noise_m_s = 0.0;
    p.sensing.latency_s = 0.0;
    p.sensing.filter_time_constant_s = Some(0.0);
    p.sensing.estimator = None;
    p.sensing.dropout_probability = 0.0;
    p.sensing.altitude_bias_sd_m = 0.0;
    p.sensing.altitude_drift_sd_m_per_h = 0.0;
    p.actuators.ballast_quantum_kg = 0.0;
    p.actuators.valve_min_open_s = 0.0;
    p.termination.clear();
    p.descent_start = None;
    p
}

impl FlightComputer {
    fn new(spec: &ClosedLoop, launch_deg: (f64, f64), watch: Option<LandingWatch>) -> Self {
        let airspaces = spec
            .termination
            .iter()
            .map(|r| match r {
                TerminationRule::AirspaceClearance { airspace, .. } => Airspace::new(airspace).ok(),
                _ => None,
            })
            .collect();
        let s = &spec.sensing;
        let estimator = match s.estimator {
            Some(Estimator::Kalman(k)) => {
                StateEstimator::kalman(k.jerk_sd_m_s3, s.altitude_noise_m, s.vertical_speed_noise_m_s)
            }
            None => StateEstimator::low_pass(s.filter_time_constant_s.unwrap_or(0.0)),
        };
        Self {
            spec: spec.clone(),
            launch_deg,
            airspaces,
            estimator,
            next_sample_s: s.sample_period_s,
            law: PiLaw {
                kp: spec.law.kp_kg_s_per_m_s,
                ki: spec.law.ki_kg_s_per_m,
                dead_band: spec.law.dead_band_m_s,
                max: spec.actuators.max_ballast_rate_kg_s,
                integral: 0.0,
            },
            bias: spec.law.predictive.map(|p| LiftBias::new(p.lift_bias_sd_kg, p.lift_bias_walk_kg)),
            hopper: Hopper { quantum_kg: spec.actuators.ballast_quantum_kg, carry_kg: 0.0 },
            law_started: false,
            lowest_m: f64::INFINITY,
            last_rate: 0.0,
            close_pending: false,
            terminate_pending: false,
            float_detected_s: None,
            climbing_seen: false,
            ground_m: 0.0,
            queue: Vec::new(),
            applied: Vec::new(),
            tracking: false,
            watch,
        }
    }

    /// Whether the flight computer runs its model (a predictive law or a landing watch).
    fn uses_model(&self) -> bool {
        self.spec.law.predictive.is_some() || self.watch.is_some()
    }

    fn bias_kg(&self) -> f64 {
        self.bias.map_or(0.0, |b| b.kg)
    }

    /// The commands decided and not yet in effect, with the actions of queued rules.
    fn queued_commands(&self, rules: &[Rule]) -> Vec<(f64, Command)> {
        self.queue
            .iter()
            .filter_map(|&(t, q)| match q {
                Queued::Command(c) => Some((t, c)),
                Queued::Rule(i) => match rules[i].action {
                    Action::OpenValve => Some((t, Command::OpenValve)),
                    Action::CloseValve => Some((t, Command::CloseValve)),
                    Action::SetBallastRate(k) => Some((t, Command::SetBallastRate(k))),
                    Action::StartBallastLaw | Action::Terminate => None,
                },
            })
            .collect()
    }

    /// Brings the model to the estimate and updates the lift bias from its one-sample prediction.
    fn track(&mut self, est: &Estimate, p: &mut dyn Predictor) {
        let applied = std::mem::take(&mut self.applied);
        let tracked = p.track(est, &applied, self.bias_kg());
        self.tracking = true;
        if let (Some(tr), Some(b), true) = (tracked, self.bias.as_mut(), est.measured) {
            b.update(
                est.vertical_speed_m_s - tr.vertical_speed_m_s,
                tr.sensitivity_m_s_per_kg,
                est.vertical_speed_variance,
            );
        }
    }

    /// Whether a termination rule fires on the estimate.
    fn termination_fires(&self, est: &Estimate) -> bool {
        let latency = self.spec.sensing.latency_s;
        self.spec.termination.iter().zip(&self.airspaces).any(|(r, a)| match r {
            TerminationRule::TimeS(_) => false, // a time event of the rule machinery
            TerminationRule::AboveAltitudeM(h) => est.altitude_m > *h,
            TerminationRule::AboveGroundM(h) => est.altitude_m - self.ground_m > *h,
            TerminationRule::DistanceFromLaunchKm(d) => est.position_deg.is_some_and(|(lat, lon)| {
                let (lat0, lon0) = self.launch_deg;
                earth::haversine_m(lat0.to_radians(), lon0.to_radians(), lat.to_radians(), lon.to_radians()) / 1000.0
                    > *d
            }),
            TerminationRule::AirspaceClearance { min_clearance_km, .. } => {
                match (a.as_ref(), est.position_ahead_deg(latency)) {
                    (Some(a), Some((lat, lon))) => {
                        a.clearance_bounds_km(lat, lon).0 < *min_clearance_km
                            && a.clearance_km(lat, lon) < *min_clearance_km
                    }
                    _ => false,
                }
            }
            TerminationRule::ClimbAfterBallastM(h) => self.law_started && est.altitude_m - self.lowest_m > *h,
        })
    }
}

impl Controller {
    /// Compiles a (validated) strategy; `launch_deg` is the launch point (latitude, longitude).
    pub fn new(strategy: &Strategy, launch_deg: (f64, f64)) -> Self {
        let mut rules = Vec::new();
        let mut push = |when, action, after| {
            rules.push(Rule { when, action, after, armed_at_s: None, fired_at_s: None, queued: false });
            rules.len() - 1
        };
        let mut watch = None;
        match strategy {
            Strategy::None {} => {}
            Strategy::Paper { float_duration_s, ballast_drop_altitude_m, ballast_rate_kg_s } => {
                let open = push(When::At(Trigger::AfterFloat(*float_duration_s)), Action::OpenValve, None);
                let z = Trigger::DescendingThrough(*ballast_drop_altitude_m);
                push(When::At(z), Action::CloseValve, Some(open));
                push(When::At(z), Action::SetBallastRate(*ballast_rate_kg_s), Some(open));
            }
            Strategy::Timed { valve, ballast } => {
                for a in valve {
                    push_valve(&mut push, a, a.open);
                }
                for a in ballast {
                    let start = push(When::At(a.start), Action::SetBallastRate(a.rate_kg_s), None);
                    if let Some(d) = a.duration_s {
                        push(When::AfterArmed(d), Action::SetBallastRate(0.0), Some(start));
                    }
                }
            }
            Strategy::ClosedLoop(c) => {
                for (k, a) in c.valve.iter().enumerate() {
                    match (k, c.descent_start, a.open) {
                        // The landing watch opens the first valve; its own trigger is the latest time.
                        (0, Some(ds), Trigger::AfterFloat(earliest)) => {
                            let rule = push_valve(&mut push, a, Trigger::AfterFloat(ds.latest_after_float_s));
                            watch = Some(LandingWatch {
                                spec: ds,
                                rule,
                                earliest_after_float_s: earliest,
                                plan: landing_plan(c),
                                last_check_s: None,
                                last_distance_km: None,
                            });
                        }
                        _ => {
                            push_valve(&mut push, a, a.open);
                        }
                    }
                }
                push(When::At(c.ballast_start), Action::StartBallastLaw, None);
                for r in &c.termination {
                    if let TerminationRule::TimeS(t) = r {
                        push(When::At(Trigger::Time(*t)), Action::Terminate, None);
                    }
                }
            }
        }
        let computer = match strategy {
            Strategy::ClosedLoop(c) => Some(Box::new(FlightComputer::new(c, launch_deg, watch))),
            _ => None,
        };
        for r in rules.iter_mut().filter(|r| r.after.is_none()) {
            r.armed_at_s = Some(0.0);
        }
        Self { rules, valve_open: false, ballast_rate_kg_s: 0.0, computer, valve_changed_s: 0.0, terminated: false }
    }

    /// Whether the payload has been cut down.
    pub fn terminated(&self) -> bool {
        self.terminated
    }

    /// Whether a closed-loop sample is due at `t_s`.
    pub fn sample_due(&self, t_s: f64) -> bool {
        !self.terminated && self.computer.as_ref().is_some_and(|f| t_s + 1e-9 >= f.next_sample_s)
    }

    /// Hands the flight computer its sample: it estimates the state, evaluates its triggers and rules
    /// on the estimate and queues what it decides for one latency later. `predictor` is its model
    /// (needed by a predictive law or a landing watch; without it they fall back on the estimate).
    pub fn sample(&mut self, m: &Measurement, predictor: Option<&mut dyn Predictor>) {
        if self.terminated {
            return;
        }
        let (valve_open, valve_changed_s) = (self.valve_open, self.valve_changed_s);
        let Some(fc) = self.computer.as_deref_mut() else { return };
        let rules = &mut self.rules;
        let est = fc.estimator.step(m);
        if let Some(r) = m.reading {
            fc.ground_m = r.ground_m;
        }
        let s = fc.spec.sensing;
        fc.next_sample_s = m.t_s + s.sample_period_s;
        let (t, at) = (est.t_s, est.t_s + s.latency_s);

        if fc.float_detected_s.is_none() {
            if est.vertical_speed_m_s > FLOAT_CLIMB_M_S {
                fc.climbing_seen = true;
            } else if fc.climbing_seen && est.vertical_speed_m_s <= 0.0 {
                fc.float_detected_s = Some(t);
            }
        }
        // Altitude triggers on the estimate, led by the latency: descending, and at or below the
        // altitude by the time the action would take effect (the estimate extrapolated one latency at
        // constant acceleration). Starting the law is the flight computer's own decision: it starts at
        // once (its commands wait for the latency anyway).
        let lead = s.latency_s;
        let ahead_m = est.altitude_m
            + (est.vertical_speed_m_s * lead + 0.5 * est.vertical_acceleration_m_s2 * lead * lead).min(0.0);
        let mut started = None;
        for (i, r) in rules.iter_mut().enumerate() {
            let when = match r.when {
                When::At(t) => t.altitude(),
                When::AfterArmed(_) => None,
            };
            if let (Some(a), true) = (when, r.pending() && !r.queued) {
                let datum = if a.above_ground { fc.ground_m } else { 0.0 };
                if est.vertical_speed_m_s < 0.0 && ahead_m - datum <= a.z_m {
                    if r.action == Action::StartBallastLaw {
                        r.fired_at_s = Some(t);
                        started = Some(i);
                    } else {
                        r.queued = true;
                        fc.queue.push((at, Queued::Rule(i)));
                    }
                }
            }
        }
        if let Some(i) = started {
            fc.law_started = true;
            for r in rules.iter_mut().filter(|r| r.after == Some(i)) {
                r.armed_at_s = Some(t);
            }
        }
        let mut predictor = predictor.filter(|_| fc.uses_model());
        let watching = fc.watch.as_ref().is_some_and(|w| {
            let r = &rules[w.rule];
            r.pending() && !r.queued && fc.float_detected_s.is_some_and(|f| t + 1e-9 >= f + w.earliest_after_float_s)
        });
        let checking = watching
            && fc.watch.as_ref().is_some_and(|w| w.last_check_s.is_none_or(|c| t - c + 1e-9 >= w.spec.check_every_s));
        if let Some(p) = predictor.as_deref_mut() {
            if fc.tracking || valve_open || fc.law_started || checking {
                fc.track(&est, p);
            }
        }
        if checking {
            if let (Some(p), Some(w)) = (predictor.as_deref_mut(), fc.watch.as_ref()) {
                let mut plan = w.plan.clone();
                if let Some(a) = plan.valve.first_mut() {
                    a.open = Trigger::Time(at);
                }
                let landing = p.landing(fc.bias.map_or(0.0, |b| b.kg), &plan).filter(|l| l.landed);
                let w = fc.watch.as_mut().expect("checked above");
                w.last_check_s = Some(t);
                if let Some(l) = landing {
                    let d = earth::haversine_m(
                        l.latitude_deg.to_radians(),
                        l.longitude_deg.to_radians(),
                        w.spec.recovery_lat_deg.to_radians(),
                        w.spec.recovery_lon_deg.to_radians(),
                    ) / 1000.0;
                    let past_nearest = w.last_distance_km.is_some_and(|p| d > p);
                    if d <= w.spec.radius_km || past_nearest {
                        rules[w.rule].queued = true;
                        fc.queue.push((at, Queued::Rule(w.rule)));
                    }
                    w.last_distance_km = Some(d);
                }
            }
        }

        if fc.law_started {
            fc.lowest_m = fc.lowest_m.min(est.altitude_m);
        }
        if !fc.terminate_pending && fc.termination_fires(&est) {
            fc.terminate_pending = true;
            fc.queue.push((at, Queued::Command(Command::Terminate)));
        }
        let descent = -est.vertical_speed_m_s;
        if valve_open && !fc.close_pending && t - valve_changed_s >= fc.spec.actuators.valve_min_dwell_s {
            let close = fc.spec.valve_rules.iter().any(|r| match *r {
                ValveRule::CloseAboveDescentSpeedMS(x) => descent > x,
                ValveRule::CloseBelowAltitudeM(h) => descent > 0.0 && est.altitude_m < h,
                ValveRule::CloseBelowAboveGroundM(h) => descent > 0.0 && est.altitude_m - fc.ground_m < h,
            });
            if close {
                fc.close_pending = true;
                fc.queue.push((at, Queued::Command(Command::CloseValve)));
            }
        }
        if fc.law_started {
            // The reference's altitude datum: sea level, or the ground under the last measured position
            // (also for the predicted altitude: the model's ground ahead is not known to it).
            let datum = if fc.spec.reference_above_ground { fc.ground_m } else { 0.0 };
            let measured = descent - reference_speed_m_s(&fc.spec.reference, est.altitude_m - datum);
            let error = match (fc.spec.law.predictive, predictor) {
                (Some(pr), Some(p)) => {
                    // Where the balloon goes if nothing more is dropped after what is already sent.
                    let mut plan = fc.queued_commands(rules);
                    plan.push((at, Command::SetBallastRate(0.0)));
                    p.predict(fc.bias_kg(), &plan, at + pr.horizon_s).map_or(measured, |x| {
                        -x.vertical_speed_m_s - reference_speed_m_s(&fc.spec.reference, x.altitude_m - datum)
                    })
                }
                _ => measured,
            };
            let asked = fc.law.update(error, s.sample_period_s);
            let rate = fc.hopper.deliver(asked, s.sample_period_s);
            if rate != fc.last_rate {
                fc.last_rate = rate;
                fc.queue.push((at, Queued::Command(Command::SetBallastRate(rate))));
            }
        }
    }

    pub fn valve_open(&self) -> bool {
        self.valve_open
    }

    /// Ballast rate commanded now, kg/s (0 = gate closed).
    pub fn ballast_rate_kg_s(&self) -> f64 {
        self.ballast_rate_kg_s
    }

    fn pending(&self) -> impl Iterator<Item = (usize, &Rule)> {
        self.rules.iter().enumerate().filter(|(_, r)| r.pending())
    }

    /// The float time the rules count from: the flight computer's own detection for a closed-loop
    /// strategy, the simulator's `float_reached_s` (exact) otherwise.
    fn float_s(&self, float_reached_s: Option<f64>) -> Option<f64> {
        match &self.computer {
            Some(f) => f.float_detected_s,
            None => float_reached_s,
        }
    }

    fn due_time(rule: &Rule, float_s: Option<f64>) -> Option<f64> {
        match rule.when {
            When::At(Trigger::Time(t)) => Some(t),
            When::At(Trigger::AfterFloat(d)) => float_s.map(|f| f + d),
            When::At(Trigger::DescendingThrough(_) | Trigger::DescendingThroughAboveGround(_)) => None,
            When::AfterArmed(d) => rule.armed_at_s.map(|a| a + d),
        }
    }

    /// The earliest time at which a pending time rule fires or a queued closed-loop decision takes
    /// effect. The closed-loop samples are not in it: the flight takes them on the way
    /// ([`Self::next_sample_s`]) and stops only where a decision they queue falls due.
    pub fn next_time_s(&self, float_reached_s: Option<f64>) -> Option<f64> {
        if self.terminated {
            return None;
        }
        let float_s = self.float_s(float_reached_s);
        let rules = self.pending().filter_map(|(_, r)| Self::due_time(r, float_s)).min_by(f64::total_cmp);
        rules.into_iter().chain(self.next_command_s()).min_by(f64::total_cmp)
    }

    /// When the earliest decision the flight computer has queued takes effect (None: none).
    pub fn next_command_s(&self) -> Option<f64> {
        self.computer
            .as_ref()
            .filter(|_| !self.terminated)
            .and_then(|f| f.queue.iter().map(|q| q.0).min_by(f64::total_cmp))
    }

    /// When the flight computer takes its next sample (None without one, or after the cut).
    pub fn next_sample_s(&self) -> Option<f64> {
        self.computer.as_ref().filter(|_| !self.terminated).map(|f| f.next_sample_s)
    }

    /// Armed altitude rules the simulator locates: (rule index, altitude) to watch for a downward
    /// crossing. None for a closed-loop strategy, whose flight computer finds them on its estimate.
    pub fn altitude_triggers(&self) -> Vec<(usize, AltitudeTrigger)> {
        if self.terminated || self.computer.is_some() {
            return Vec::new();
        }
        self.altitude_rules()
    }

    fn altitude_rules(&self) -> Vec<(usize, AltitudeTrigger)> {
        self.pending()
            .filter_map(|(i, r)| match r.when {
                When::At(t) => t.altitude().map(|a| (i, a)),
                When::AfterArmed(_) => None,
            })
            .collect()
    }

    fn fire(&mut self, index: usize, t_s: f64) -> Action {
        let action = self.rules[index].action;
        self.rules[index].fired_at_s = Some(t_s);
        self.apply(action, t_s);
        for r in self.rules.iter_mut().filter(|r| r.after == Some(index)) {
            r.armed_at_s = Some(t_s);
        }
        action
    }

    fn apply(&mut self, action: Action, t_s: f64) {
        match action {
            Action::OpenValve | Action::CloseValve => {
                let open = action == Action::OpenValve;
                if let Some(f) = self.computer.as_deref_mut() {
                    // The valve's minimum open time: a close before it waits.
                    let until = self.valve_changed_s + f.spec.actuators.valve_min_open_s;
                    if !open && self.valve_open && t_s + 1e-9 < until {
                        f.queue.push((until, Queued::Command(Command::CloseValve)));
                        return;
                    }
                    f.applied.push((t_s, if open { Command::OpenValve } else { Command::CloseValve }));
                    if !open {
                        f.close_pending = false;
                    }
                }
                if open != self.valve_open {
                    self.valve_changed_s = t_s;
                }
                self.valve_open = open;
            }
            Action::SetBallastRate(k) => {
                if let Some(f) = self.computer.as_deref_mut() {
                    f.applied.push((t_s, Command::SetBallastRate(k)));
                }
                self.ballast_rate_kg_s = k;
            }
            Action::StartBallastLaw => {
                if let Some(f) = self.computer.as_deref_mut() {
                    f.law_started = true;
                }
            }
            Action::Terminate => {
                self.terminated = true;
                self.ballast_rate_kg_s = 0.0;
            }
        }
    }

    /// Fires every time rule that is due at `t_s` (repeatedly, since firing can arm rules that are due
    /// at once), after carrying out the flight computer's decisions whose latency has passed. Returns
    /// the actions taken, in order.
    pub fn fire_due(&mut self, t_s: f64, float_reached_s: Option<f64>) -> Vec<Action> {
        let mut done = Vec::new();
        if self.terminated {
            return done;
        }
        let due: Vec<Queued> = match self.computer.as_deref_mut() {
            Some(f) => {
                let (due, later): (Vec<_>, Vec<_>) = f.queue.drain(..).partition(|p| p.0 <= t_s + 1e-9);
                f.queue = later;
                due.into_iter().map(|p| p.1).collect()
            }
            None => Vec::new(),
        };
        for q in due {
            let a = match q {
                Queued::Command(Command::SetBallastRate(k)) => Some(Action::SetBallastRate(k)),
                Queued::Command(Command::OpenValve) => Some(Action::OpenValve),
                Queued::Command(Command::CloseValve) => Some(Action::CloseValve),
                Queued::Command(Command::Terminate) => Some(Action::Terminate),
                Queued::Rule(i) if self.rules[i].fired_at_s.is_none() => {
                    done.push(self.fire(i, t_s));
                    None
                }
                Queued::Rule(_) => None,
            };
            if let Some(a) = a {
                self.apply(a, t_s);
                done.push(a);
            }
            if self.terminated {
                return done;
            }
        }
        let float_s = self.float_s(float_reached_s);
        loop {
            let due = self
                .pending()
                .filter(|(_, r)| !r.queued)
                .filter_map(|(i, r)| Self::due_time(r, float_s).map(|d| (i, d)))
                .filter(|&(_, d)| d <= t_s + 1e-9)
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            match due {
                Some((i, _)) => {
                    done.push(self.fire(i, t_s));
                    if self.terminated {
                        return done;
                    }
                }
                None => return done,
            }
        }
    }

    /// The armed altitude rules that never fired: triggers the flight never met (in altitude
    /// order, each once).
    pub fn unmet_altitude_triggers(&self) -> Vec<AltitudeTrigger> {
        let mut z: Vec<AltitudeTrigger> = self.altitude_rules().into_iter().map(|(_, a)| a).collect();
        z.sort_by(|a, b| a.above_ground.cmp(&b.above_ground).then(a.z_m.total_cmp(&b.z_m)));
        z.dedup();
        z
    }

    /// Fires an altitude rule whose crossing was located, together with every other armed rule at the
    /// same altitude (they are crossed at the same instant).
    pub fn fire_altitude(&mut self, index: usize, t_s: f64) -> Vec<Action> {
        let Some(z) = (match self.rules[index].when {
            When::At(t) => t.altitude(),
            When::AfterArmed(_) => None,
        }) else {
            return Vec::new();
        };
        let same: Vec<usize> = self
            .altitude_triggers()
            .into_iter()
            .filter(|&(_, a)| a.above_ground == z.above_ground && (a.z_m - z.z_m).abs() < 1e-6)
            .map(|(i, _)| i)
            .collect();
        same.into_iter().map(|i| self.fire(i, t_s)).collect()
    }
}

#[cfg(test)]
mod tests;
