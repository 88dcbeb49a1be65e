//! Judging a simulated flight against a mission: each requirement with its margin, the objective, and
//! a finite, graded penalty for every requirement missed, so that an optimiser can move back towards
//! feasibility (never NaN, never an error for a physical outcome).

use crate::config::mission::{LandingSurfaceRule, Mission};
use crate::control::strategy::Strategy;
use crate::environment::airspace::LocalPlane;
use crate::environment::surface::Surface;
use crate::error::ZpbError;
use crate::sim::flight::{EventKind, Flight, FlightOutcome};
use crate::sim::summary::{Summary, FLOAT_BAND_M};
use serde::{Deserialize, Serialize};

/// Every missed requirement costs at least this much, more than any feasible objective.
pub const PENALTY_BASE: f64 = 1.0e4;
/// Objective weight on ballast used, per kg (a small tie-breaker).
pub const BALLAST_WEIGHT_PER_KG: f64 = 1.0e-3;
/// Climb after the drop starts that counts as re-ascent, m.
pub const REASCENT_TOLERANCE_M: f64 = 1.0;

/// The requirements a flight is judged on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum RequirementKind {
    /// It touched down (not still aloft, out of gas or at the ceiling).
    Landed,
    /// Time at float, s.
    MinFloatS,
    /// Smallest clearance from the airspace boundary over the trajectory, km.
    AirspaceClearanceKm,
    #[serde(rename = "max_landing_speed_m_s")]
    MaxLandingSpeedMS,
    BallastUsedKg,
    /// Seconds flown with the ballast gone before touchdown.
    BallastLeftUntilTouchdownS,
    MaxFlightTimeS,
    /// Climb after the ballast drop started, m.
    ClimbAfterDropM,
    /// Touched down on land (only with `requirements.landing_surface: land`).
    LandingOnLand,
}

impl RequirementKind {
    pub fn as_str(self) -> &'static str {
        match self {
            RequirementKind::Landed => "landed",
            RequirementKind::MinFloatS => "min_float_s",
            RequirementKind::AirspaceClearanceKm => "airspace_clearance_km",
            RequirementKind::MaxLandingSpeedMS => "max_landing_speed_m_s",
            RequirementKind::BallastUsedKg => "ballast_used_kg",
            RequirementKind::BallastLeftUntilTouchdownS => "ballast_left_until_touchdown_s",
            RequirementKind::MaxFlightTimeS => "max_flight_time_s",
            RequirementKind::ClimbAfterDropM => "climb_after_drop_m",
            RequirementKind::LandingOnLand => "landing_on_land",
        }
    }

    /// Penalty per unit of shortfall (on top of [`PENALTY_BASE`]).
    fn penalty_scale(self) -> f64 {
        match self {
            RequirementKind::Landed | RequirementKind::LandingOnLand => 0.0,
            RequirementKind::MinFloatS
            | RequirementKind::BallastLeftUntilTouchdownS
            | RequirementKind::MaxFlightTimeS => 0.1,
            RequirementKind::AirspaceClearanceKm | RequirementKind::MaxLandingSpeedMS => 100.0,
            RequirementKind::BallastUsedKg | RequirementKind::ClimbAfterDropM => 1.0,
        }
    }
}

/// One requirement with its limit, the simulated value and the margin (positive = satisfied with room).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Requirement {
    #[serde(rename = "name")]
    pub kind: RequirementKind,
    pub limit: f64,
    pub value: f64,
    pub margin: f64,
    pub satisfied: bool,
}

/// A flight judged against a mission.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    pub summary: Summary,
    pub requirements: Vec<Requirement>,
    pub feasible: bool,
    /// Weighted drift + landing speed² + ballast term.
    pub objective: f64,
    pub penalty: f64,
    /// Landing (or end) point in the drift plane, km east/north of the drift origin.
    pub end_point_km: [f64; 2],
    pub landing_speed_m_s: f64,
    pub ballast_used_kg: f64,
    pub climb_after_drop_m: f64,
}

impl Assessment {
    pub fn cost(&self) -> f64 {
        self.objective + self.penalty
    }
    /// The requirement of this kind (every assessment has each kind once, but `landing_on_land`
    /// only when the mission asks for it).
    pub fn requirement(&self, kind: RequirementKind) -> &Requirement {
        self.requirements.iter().find(|r| r.kind == kind).expect("every requirement kind is assessed")
    }
    /// Requirements missed, worst first (by margin relative to the limit).
    pub fn binding(&self) -> Vec<&Requirement> {
        let mut v: Vec<&Requirement> = self.requirements.iter().filter(|r| !r.satisfied).collect();
        v.sort_by(|a, b| (a.margin / a.limit.abs().max(1.0)).total_cmp(&(b.margin / b.limit.abs().max(1.0))));
        v
    }
}

fn req(kind: RequirementKind, limit: f64, value: f64, margin: f64) -> Requirement {
    Requirement { kind, limit, value, margin, satisfied: margin >= 0.0 }
}

/// Whether the balloon climbed back after the ballast drop started (more than
/// [`REASCENT_TOLERANCE_M`]), or never landed: the one definition of "too much ballast".
pub fn climbs_back(flight: &Flight) -> bool {
    flight.outcome != FlightOutcome::Landed || flight.climb_after_ballast_start_m() > REASCENT_TOLERANCE_M
}

/// A flight of a mission's scenario under a given strategy, judged against the mission.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionFlight {
    pub flight: Flight,
    /// The flight's summary (its `inputs` echo left for the caller to fill).
    pub summary: Summary,
    /// Every requirement with its limit, value and margin.
    pub requirements: Vec<Requirement>,
    /// Every requirement met.
    pub feasible: bool,
}

/// Flies `strategy` on `mission`'s scenario and judges it against the mission's requirements: what
/// a crew asks of a strategy it chose itself rather than the planner's.
pub fn fly_mission(mission: &Mission, strategy: &Strategy) -> Result<MissionFlight, ZpbError> {
    let (flight, summary) = crate::fly(&mission.scenario, strategy)?;
    let a = assess(mission, &flight, summary);
    Ok(MissionFlight { flight, summary: a.summary, requirements: a.requirements, feasible: a.feasible })
}

/// Judges `flight` (already summarised) against `mission`.
pub fn assess(mission: &Mission, flight: &Flight, summary: Summary) -> Assessment {
    let r = &mission.requirements;
    let w = &mission.objective;
    let landed = flight.outcome == FlightOutcome::Landed;
    let (olat, olon) = mission.drift_origin_deg();
    let plane = LocalPlane::new(olat, olon);
    let fin = flight.final_state;
    let end_point_km = plane.project(fin.latitude_deg(), fin.longitude_deg());
    let drift_km = (end_point_km[0].powi(2) + end_point_km[1].powi(2)).sqrt();
    let landing_speed_m_s = fin.vertical_speed_m_s.abs();

    // Float duration: float reached until the balloon is FLOAT_BAND_M below that altitude.
    let float_s = match (flight.float_reached_s, summary.float_altitude_m) {
        (Some(tf), Some(zf)) => {
            flight
                .samples
                .iter()
                .find(|s| s.t_s > tf && s.state.altitude_m < zf - FLOAT_BAND_M)
                .map_or(flight.final_time_s, |s| s.t_s)
                - tf
        }
        _ => 0.0,
    };
    // Airspace: the smallest clearance over the trajectory (samples every 10 s and the end point).
    let track: Vec<(f64, f64)> = flight
        .samples
        .iter()
        .map(|s| s.state)
        .chain(std::iter::once(fin))
        .map(|s| (s.latitude_deg(), s.longitude_deg()))
        .collect();
    let clearance_km = mission.airspace().min_clearance_km(&track);
    let climb_after_drop_m = flight.climb_after_ballast_start_m();
    let empty_t = flight.events.iter().find(|e| e.kind == EventKind::BallastEmpty).map(|e| e.t_s);
    let ballast_used_kg = summary.ballast_dropped_kg;
    let left_at_touchdown =
        if empty_t.is_some() && landed { -(flight.final_time_s - empty_t.unwrap_or(0.0)) } else { 0.0 };

    let mut requirements = vec![
        req(RequirementKind::Landed, 1.0, f64::from(u8::from(landed)), if landed { 0.0 } else { -1.0 }),
        req(RequirementKind::MinFloatS, r.min_float_s, float_s, float_s - r.min_float_s),
        req(RequirementKind::AirspaceClearanceKm, 0.0, clearance_km, clearance_km),
        req(
            RequirementKind::MaxLandingSpeedMS,
            r.max_landing_speed_m_s,
            landing_speed_m_s,
            if landed { r.max_landing_speed_m_s - landing_speed_m_s } else { -landing_speed_m_s.max(1.0) },
        ),
        req(RequirementKind::BallastUsedKg, r.ballast_kg, ballast_used_kg, r.ballast_kg - ballast_used_kg),
        // Seconds flown with the ballast gone before touchdown (0 when some is left).
        req(RequirementKind::BallastLeftUntilTouchdownS, 0.0, left_at_touchdown.abs(), left_at_touchdown),
        req(
            RequirementKind::MaxFlightTimeS,
            r.max_flight_time_s,
            flight.final_time_s,
            r.max_flight_time_s - flight.final_time_s,
        ),
        req(
            RequirementKind::ClimbAfterDropM,
            REASCENT_TOLERANCE_M,
            climb_after_drop_m,
            REASCENT_TOLERANCE_M - climb_after_drop_m,
        ),
    ];
    if r.landing_surface == LandingSurfaceRule::Land {
        // 1 on land, 0 in water or not landed (where it would come down is unknown).
        let on_land = f64::from(u8::from(summary.landing_surface == Some(Surface::Land)));
        requirements.push(req(RequirementKind::LandingOnLand, 1.0, on_land, on_land - 1.0));
    }
    // Graded penalties: a base per missed requirement plus its shortfall on a scale of its own.
    let mut penalty: f64 = requirements
        .iter()
        .filter(|q| !q.satisfied)
        .map(|q| PENALTY_BASE + q.kind.penalty_scale() * (-q.margin).min(1e6))
        .sum();
    if !landed {
        // Lower is closer to landing.
        penalty += fin.altitude_m.max(0.0) / 10.0;
    }
    let objective = w.drift_weight_per_km * drift_km
        + w.landing_speed_weight * landing_speed_m_s.powi(2)
        + BALLAST_WEIGHT_PER_KG * ballast_used_kg;
    let feasible = requirements.iter().all(|q| q.satisfied);
    Assessment {
        summary,
        requirements,
        feasible,
        objective,
        penalty,
        end_point_km,
        landing_speed_m_s,
        ballast_used_kg,
        climb_after_drop_m,
    }
}
