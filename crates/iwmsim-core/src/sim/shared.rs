//! What the runs of one study share, passed explicitly ([`crate::Simulation::run_shared`]):
//! the ISO road chunks ([`RoadCache`]) and the lead-ins' onset states (docs/MODEL.md §8,
//! "Shared lead-ins"). One store serves one study (a sweep's workers share it) and goes with it:
//! nothing is kept beyond its owner, and results are identical with and without it.

use std::sync::{Arc, Mutex};

use super::record::State;
use crate::road::RoadCache;
use crate::scenario::ResolvedScenario;

/// What a lead-in depends on: the resolved scenario with what acts only in the window set to
/// fixed values ([`ResolvedScenario::lead_in_key`]), compared field by field.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LeadInKey(pub(crate) Box<ResolvedScenario>);

/// The caches a study's runs share.
#[derive(Debug, Default)]
pub struct Shared {
    roads: Arc<RoadCache>,
    lead_ins: Mutex<Vec<(LeadInKey, State)>>,
}

impl Shared {
    /// The road chunks.
    pub fn roads(&self) -> &Arc<RoadCache> {
        &self.roads
    }

    /// The number of lead-ins kept.
    pub fn lead_ins(&self) -> usize {
        self.lead_ins.lock().map_or(0, |m| m.len())
    }

    /// The kept onset state of the lead-in `key`, if any.
    pub(crate) fn onset(&self, key: &LeadInKey) -> Option<State> {
        self.lead_ins.lock().ok()?.iter().find(|(k, _)| k == key).map(|(_, s)| s.clone())
    }

    /// Keeps the onset state `s` of the lead-in `key`.
    pub(crate) fn keep(&self, key: &LeadInKey, s: State) {
        if let Ok(mut kept) = self.lead_ins.lock()
            && !kept.iter().any(|(k, _)| k == key)
        {
            kept.push((key.clone(), s));
        }
    }
}
