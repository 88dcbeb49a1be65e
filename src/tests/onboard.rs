//! The flight computer's model (`sim::onboard`) against the simulator itself: when the truth is the
//! nominal, the model set to the true state predicts what the full simulation flies; and a closed-loop
//! controller acts on what its sensors measure, not on the true state.

use crate::control::closed_loop::Command;
use crate::control::controller::Action;
use crate::control::estimation::{Estimate, StateEstimator};
use crate::control::measurement::{Measurement, Reading};
use crate::control::predictor::Predictor;
use crate::control::strategy::{BallastAction, Strategy, Trigger, ValveAction};
use crate::sim::flight::{simulate, EventKind, Sample, SimOptions};
use crate::sim::onboard::OnboardModel;
use crate::sim::sensors::SensorModel;
use crate::{Flight, FlightOutcome, Scenario};

/// A timed strategy of Mission A's shape: float, valve open until about 10 km, then ballast fast and
/// then slowly until it runs out (2.56 h, landing at 2.1 m/s).
fn mission_like() -> Strategy {
    Strategy::Timed {
        valve: vec![ValveAction { open: Trigger::Time(5000.0), close: Some(Trigger::Time(6850.0)), duration_s: None }],
        ballast: vec![
            BallastAction { start: Trigger::Time(6850.0), rate_kg_s: 2.5, duration_s: None },
            BallastAction { start: Trigger::Time(7400.0), rate_kg_s: 0.4, duration_s: None },
        ],
    }
}

/// The flight's commands as the flight computer would have logged them.
fn commands(f: &Flight) -> Vec<(f64, Command)> {
    f.events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::Control(Action::OpenValve) => Some((e.t_s, Command::OpenValve)),
            EventKind::Control(Action::CloseValve) => Some((e.t_s, Command::CloseValve)),
            EventKind::Control(Action::SetBallastRate(k)) => Some((e.t_s, Command::SetBallastRate(k))),
            _ => None,
        })
        .collect()
}

fn sample_at(f: &Flight, t: f64) -> Sample {
    *f.samples.iter().find(|s| (s.t_s - t).abs() < 1e-9).expect("a recorded sample")
}

/// The estimate that is the true state (a perfect sensor).
fn exact(s: &Sample) -> Estimate {
    let mut e = StateEstimator::low_pass(0.0).step(&Measurement {
        t_s: s.t_s,
        reading: Some(Reading {
            altitude_m: s.state.altitude_m,
            vertical_speed_m_s: s.state.vertical_speed_m_s,
            latitude_deg: s.state.latitude_deg(),
            longitude_deg: s.state.longitude_deg(),
            ground_m: 0.0,
        }),
    });
    e.t_s = s.t_s;
    e
}

#[test]
fn the_predictor_equals_the_full_simulation_when_the_truth_is_nominal() {
    let sc = Scenario::embedded_default();
    let setup = &sc.setup;
    let truth = simulate(setup, &mission_like(), &SimOptions::default()).unwrap();
    assert_eq!(truth.outcome, FlightOutcome::Landed);
    let cmds = commands(&truth);
    // Set the model on the true state at 7000 s (valve closed, ballast flowing at 2.5 kg/s), with the
    // commands that took effect before; predict to 7600 s through the later command.
    let t1 = 7000.0;
    let mut m = OnboardModel::new(setup);
    let applied: Vec<_> = cmds.iter().copied().filter(|c| c.0 <= t1).collect();
    let queued: Vec<_> = cmds.iter().copied().filter(|c| c.0 > t1).collect();
    assert!(m.track(&exact(&sample_at(&truth, t1)), &applied, 0.0).is_none(), "the first call has no prediction");
    let (_, s1) = m.point();
    let at = sample_at(&truth, t1).state;
    // Its own unmeasured states came by flying the same nominal model under the same commands.
    assert!(
        (s1.gas_temperature_k - at.gas_temperature_k).abs() < 1e-3,
        "{} vs {}",
        s1.gas_temperature_k,
        at.gas_temperature_k
    );
    assert!((s1.helium_mass_kg - at.helium_mass_kg).abs() < 1e-3);
    assert!((s1.ballast_mass_kg - at.ballast_mass_kg).abs() < 1e-3);
    let p = m.predict(0.0, &queued, 7600.0).unwrap();
    let want = sample_at(&truth, 7600.0).state;
    assert!(!p.landed && (p.t_s - 7600.0).abs() < 1e-9);
    // Two integrations of the same equations with the same tolerances (restarted at 7000 s): within
    // a metre and a centimetre per second after 600 s of descent (the tolerance study of SimOptions
    // moves the whole landing point by ~60 m).
    assert!((p.altitude_m - want.altitude_m).abs() < 1.0, "{} vs {}", p.altitude_m, want.altitude_m);
    assert!((p.vertical_speed_m_s - want.vertical_speed_m_s).abs() < 0.01);
    assert!(
        (p.latitude_deg - want.latitude_deg()).abs() < 1e-4 && (p.longitude_deg - want.longitude_deg()).abs() < 1e-4
    );
    // To the ground, through the ballast running out: the touchdown the full simulation flies.
    assert!(truth.events.iter().any(|e| e.kind == EventKind::BallastEmpty));
    let p = m.predict(0.0, &queued, setup.time_limit_s).unwrap();
    assert!(p.landed && (p.t_s - truth.final_time_s).abs() < 2.0, "{} vs {}", p.t_s, truth.final_time_s);
    assert!((p.vertical_speed_m_s - truth.final_state.vertical_speed_m_s).abs() < 0.01);

    // The one-sample prediction from the true state at 7000 s to 7020 s is the truth there, and
    // extra weight makes it descend faster: a negative sensitivity, smaller than a free fall's
    // −g·20 s / (gross mass), since the virtual mass and the drag take part of it.
    let tr = m.track(&exact(&sample_at(&truth, 7020.0)), &[], 0.0).unwrap();
    let want = sample_at(&truth, 7020.0).state;
    assert!((tr.vertical_speed_m_s - want.vertical_speed_m_s).abs() < 1e-3, "{}", tr.vertical_speed_m_s);
    let sys = &setup.system;
    let gross = sys.film_mass_kg + sys.payload_mass_kg + at.ballast_mass_kg + at.helium_mass_kg;
    let free_fall = -9.8 * 20.0 / gross;
    assert!(
        tr.sensitivity_m_s_per_kg < 0.0 && tr.sensitivity_m_s_per_kg > free_fall,
        "{} vs {free_fall}",
        tr.sensitivity_m_s_per_kg
    );
}

#[test]
fn a_lift_bias_is_extra_weight_the_model_carries() {
    // Predicted with 50 kg of bias the balloon descends faster than without (by 0.2 m/s or more after
    // 200 s: the drag takes most of the extra weight within a minute), and the bias does not stay in
    // the model's ballast (it is not ballast the flight computer could drop).
    let sc = Scenario::embedded_default();
    let truth = simulate(&sc.setup, &mission_like(), &SimOptions::default()).unwrap();
    let cmds = commands(&truth);
    let mut m = OnboardModel::new(&sc.setup);
    let applied: Vec<_> = cmds.iter().copied().filter(|c| c.0 <= 7000.0).collect();
    m.track(&exact(&sample_at(&truth, 7000.0)), &applied, 0.0);
    let plain = m.predict(0.0, &[], 7200.0).unwrap();
    let heavy = m.predict(50.0, &[], 7200.0).unwrap();
    assert!(
        heavy.vertical_speed_m_s < plain.vertical_speed_m_s - 0.2,
        "{} vs {}",
        heavy.vertical_speed_m_s,
        plain.vertical_speed_m_s
    );
    let before = m.point().1.ballast_mass_kg;
    m.track(&exact(&sample_at(&truth, 7020.0)), &[], 50.0);
    let after = m.point().1.ballast_mass_kg;
    // 20 s at 2.5 kg/s: 50 kg dropped, the bias gone again.
    assert!((before - after - 50.0).abs() < 1e-6, "{before} → {after}");
}

#[test]
fn the_controller_acts_on_what_it_measures_not_on_the_truth() {
    // The example closed loop (valve closed and ballast started descending through 10 km,
    // noiseless, no latency) with an altitude sensor that reads `bias` off the truth: the valve
    // closes at the first sample whose measured altitude is at or below 10 km, so the true
    // altitude there is 10 km − bias, within one sample's descent (20 s at under 16 m/s).
    let sc = Scenario::embedded_default();
    let mut c = match Strategy::from_json(include_str!("../../strategies/closed-loop-example.json")) {
        Ok(Strategy::ClosedLoop(c)) => c,
        other => panic!("{other:?}"),
    };
    c.sensing.altitude_bias_sd_m = 500.0;
    // A seed whose bias is large (the first with |bias| > 400 m).
    c.seed = (0..).find(|&k| SensorModel::new(&c.sensing, k).altitude_bias_m().abs() > 400.0).unwrap();
    let bias = SensorModel::new(&c.sensing, c.seed).altitude_bias_m();
    let f = simulate(&sc.setup, &Strategy::ClosedLoop(c), &SimOptions::default()).unwrap();
    let close = f.events.iter().find(|e| e.kind == EventKind::Control(Action::CloseValve)).unwrap();
    let expected = 10_000.0 - bias;
    assert!(
        close.state.altitude_m <= expected && close.state.altitude_m > expected - 320.0,
        "closed at {} m true, bias {bias} m",
        close.state.altitude_m
    );
}
