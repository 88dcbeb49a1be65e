//! A scenario whose weather is an ensemble forecast (`"kind": "ensemble"`): which member it flies,
//! and flying another one.

use crate::config::scenario::Scenario;
use crate::environment::weather::ensemble::GfsEnsemble;
use crate::environment::{Atmosphere, Wind};
use crate::error::ZpbError;
use crate::warning::WarningCode;
use std::sync::Arc;

/// The ensemble a scenario's weather comes from, and the member it flies.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleWeather {
    pub members: Arc<GfsEnsemble>,
    /// Index (into `members`) of the member flown.
    pub flown: usize,
    /// Whether the atmosphere and the wind come from the ensemble (at least one does).
    pub atmosphere: bool,
    pub wind: bool,
}

impl EnsembleWeather {
    /// The number of the member flown (0 for the control).
    pub fn flown_number(&self) -> u32 {
        self.members.number(self.flown)
    }

    /// Which member a single flight (`simulate`, `plan`, the tables) flies, in words.
    pub fn flown_note(&self) -> String {
        match self.flown_number() {
            0 => "a single flight (simulate, plan, the tables) flies ensemble member 0 (the control)".into(),
            k if self.members.index_of(0).is_none() && self.flown == 0 => format!(
                "a single flight (simulate, plan, the tables) flies ensemble member {k} (the first listed: there is no control, member 0)"
            ),
            k => format!("a single flight (simulate, plan, the tables) flies ensemble member {k}"),
        }
    }
}

impl Scenario {
    /// The number of the ensemble member this scenario flies (`None`: its weather is no ensemble).
    pub fn ensemble_member(&self) -> Option<u32> {
        self.ensemble.as_ref().map(EnsembleWeather::flown_number)
    }

    /// Makes this scenario fly the member at `index` of its ensemble: its atmosphere and wind (those
    /// the ensemble gives); written out ([`Scenario::to_json`]) it names that member, so that it
    /// flies it again. Nothing changes for a scenario without an ensemble.
    pub(crate) fn fly_member_index(&mut self, index: usize) {
        let Some(e) = &mut self.ensemble else { return };
        e.flown = index;
        let field = e.members.field(index);
        let env = &mut self.setup.environment;
        // The ground's forecast heights are the member's too (as the scenario's reading takes them:
        // from the atmosphere's forecast, else the wind's), so that the run's file replays it.
        if e.atmosphere || !matches!(env.atmosphere, Atmosphere::Gfs(_)) {
            env.ground_model.orography = Some(field.clone()).filter(|g| g.has_orography());
        }
        if e.atmosphere {
            env.atmosphere = Atmosphere::Gfs(field.clone());
        }
        if e.wind {
            env.wind = Wind::Gfs(field);
        }
    }

    /// A copy flying ensemble member `number` (`zpb simulate --member N`); an error names the
    /// members there are, or says that the weather is no ensemble.
    ///
    /// ```
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/ensemble-example.json");
    /// let scenario = zpb::Scenario::from_path(path)?;
    /// assert_eq!(scenario.ensemble_member(), Some(0)); // the control
    /// let second = scenario.with_member(2)?;
    /// assert_eq!(second.ensemble_member(), Some(2));
    /// // Written out, it names the member it flies.
    /// assert_eq!(second.to_json()["wind"]["member"], 2);
    /// assert_eq!(scenario.with_member(7).unwrap_err().field(), Some("--member"));
    /// # Ok::<(), zpb::ZpbError>(())
    /// ```
    pub fn with_member(&self, number: u32) -> Result<Scenario, ZpbError> {
        let invalid = |rule: String| ZpbError::Invalid {
            path: self.source().to_string(),
            field: "--member".into(),
            value: number.to_string(),
            rule,
        };
        let e = self.ensemble.as_ref().ok_or_else(|| {
            invalid("the scenario's weather is no ensemble (`\"kind\": \"ensemble\"` in its atmosphere or wind)".into())
        })?;
        let index = e.members.index_of(number).ok_or_else(|| {
            let numbers: Vec<String> = e.members.numbers().iter().map(u32::to_string).collect();
            invalid(format!("must be one of the ensemble's members: {}", numbers.join(", ")))
        })?;
        let mut s = self.clone();
        s.fly_member_index(index);
        if let Some(e) = &s.ensemble {
            let note = e.flown_note();
            if let Some(w) = s.warnings.iter_mut().find(|w| w.code == WarningCode::EnsembleMember) {
                w.message = note;
            }
        }
        Ok(s)
    }
}
