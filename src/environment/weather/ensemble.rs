//! An ensemble forecast (e.g. the GEFS: a control and perturbed members): its members, each a
//! GFS-like field. Every member's files are read and checked when the scenario is ([`GfsFiles`]);
//! a member's values are unpacked the first time a flight flies it, so that a scenario of 31
//! members loads in about the time of one, and a Monte Carlo unpacks each member once, on whichever
//! thread first draws it.

use crate::environment::weather::gfs::{GfsField, GfsFiles, GribError, GribProblem};
use std::sync::{Arc, OnceLock};

/// One member: its number (0 the control, as GRIB2's perturbation number) and its forecast.
#[derive(Clone)]
pub struct EnsembleMember {
    pub number: u32,
    files: GfsFiles,
    /// Unpacked on first use (sequentially: a rayon worker that waited on the cell while it ran
    /// parallel work of its own could be handed a job needing the same cell).
    field: OnceLock<Arc<GfsField>>,
}

/// The members of an ensemble, in the scenario's order.
#[derive(Clone)]
pub struct GfsEnsemble {
    members: Vec<EnsembleMember>,
}

impl GfsEnsemble {
    /// The members, read and checked; at least one, numbers distinct (the caller checks both).
    pub fn new(members: Vec<(u32, GfsFiles)>) -> Self {
        Self {
            members: members
                .into_iter()
                .map(|(number, files)| EnsembleMember { number, files, field: OnceLock::new() })
                .collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// The members' numbers, in order.
    pub fn numbers(&self) -> Vec<u32> {
        self.members.iter().map(|m| m.number).collect()
    }

    /// The number of the member at `index`.
    pub fn number(&self, index: usize) -> u32 {
        self.members[index].number
    }

    /// The index of the member numbered `number`.
    pub fn index_of(&self, number: u32) -> Option<usize> {
        self.members.iter().position(|m| m.number == number)
    }

    /// The field of the member at `index`, unpacked on first use.
    pub fn field(&self, index: usize) -> Arc<GfsField> {
        let m = &self.members[index];
        m.field.get_or_init(|| Arc::new(m.files.decode())).clone()
    }

    /// The index of the unpacked member whose field `field` is (the same one, else an equal one);
    /// `None` when no unpacked member has it.
    pub fn index_of_field(&self, field: &Arc<GfsField>) -> Option<usize> {
        let unpacked = |m: &EnsembleMember| m.field.get().cloned();
        (self.members.iter().position(|m| unpacked(m).is_some_and(|f| Arc::ptr_eq(&f, field))))
            .or_else(|| self.members.iter().position(|m| unpacked(m).is_some_and(|f| *f == **field)))
    }

    /// Unpacks every member not unpacked yet, the members in parallel.
    pub fn decode_all(&self) {
        use rayon::prelude::*;
        (0..self.len()).into_par_iter().for_each(|k| {
            self.field(k);
        });
    }
}

impl PartialEq for GfsEnsemble {
    /// The same members (numbers and files); whether they are unpacked yet does not matter.
    fn eq(&self, other: &Self) -> bool {
        self.members.len() == other.members.len()
            && self.members.iter().zip(&other.members).all(|(a, b)| a.number == b.number && a.files == b.files)
    }
}

impl std::fmt::Debug for GfsEnsemble {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let unpacked = self.members.iter().filter(|m| m.field.get().is_some()).count();
        f.debug_struct("GfsEnsemble").field("members", &self.numbers()).field("unpacked", &unpacked).finish()
    }
}

pub use crate::environment::weather::grib2::write::MemberRecipe;

/// Makes an ensemble member from a GFS GRIB2 file (`name` labels errors): its height, temperature
/// and winds on isobaric levels and its surface height, cut to the recipe's box, the winds shifted by
/// the recipe's vector, in a GRIB2 file of its own (template 4.1 with the member's perturbation
/// number, simple packing). The tests and `scenarios/ensemble-example.json` make their members so
/// (`cargo run --example ensemble_members`); a real ensemble comes from `zpb weather fetch --model gefs`.
pub fn member_file(name: &str, bytes: &[u8], recipe: &MemberRecipe) -> Result<Vec<u8>, GribError> {
    crate::environment::weather::grib2::write::member_from(bytes, recipe)
        .map_err(|e| GribError { source_name: name.to_string(), problem: GribProblem::Member(e) })
}
