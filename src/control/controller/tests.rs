//! The rule machine on open-loop strategies (the simulator locates their triggers).

use super::*;

#[test]
fn paper_strategy_sequence() {
    let s = Strategy::Paper { float_duration_s: 1800.0, ballast_drop_altitude_m: 10_000.0, ballast_rate_kg_s: 1.0 };
    let mut c = Controller::new(&s, (39.0, 105.0));
    // Before float is reached nothing is due and no altitude rule is armed.
    assert_eq!(c.next_time_s(None), None);
    assert!(c.altitude_triggers().is_empty());
    assert_eq!(c.next_time_s(Some(5000.0)), Some(6800.0));
    assert!(c.fire_due(6799.0, Some(5000.0)).is_empty());
    assert_eq!(c.fire_due(6800.0, Some(5000.0)), vec![Action::OpenValve]);
    assert!(c.valve_open());
    let alt = c.altitude_triggers();
    assert_eq!(alt.len(), 2);
    let acts = c.fire_altitude(alt[0].0, 9000.0);
    assert_eq!(acts, vec![Action::CloseValve, Action::SetBallastRate(1.0)]);
    assert!(!c.valve_open());
    assert_eq!(c.ballast_rate_kg_s(), 1.0);
    assert!(c.altitude_triggers().is_empty());
}

#[test]
fn timed_valve_with_duration() {
    let s = Strategy::Timed {
        valve: vec![crate::control::strategy::ValveAction {
            open: Trigger::Time(100.0),
            close: None,
            duration_s: Some(50.0),
        }],
        ballast: vec![],
    };
    let mut c = Controller::new(&s, (39.0, 105.0));
    assert_eq!(c.next_time_s(None), Some(100.0));
    c.fire_due(100.0, None);
    assert!(c.valve_open());
    assert_eq!(c.next_time_s(None), Some(150.0));
    c.fire_due(150.0, None);
    assert!(!c.valve_open());
    assert_eq!(c.next_time_s(None), None);
}
