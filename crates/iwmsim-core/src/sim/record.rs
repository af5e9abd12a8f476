//! What a run hands out: its state as a snapshot ([`State`]), its samples ([`Sample`]) and the
//! recorders that receive them at the output rate ([`Recorder`]).

use crate::plant::{BodyState, CornerState, PlantState};
pub use crate::series::{CornerSample, Sample};

/// A snapshot of a plant's state: the body's and each corner's, in the corners' order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct State {
    /// The body's.
    pub body: BodyState,
    /// Each corner's.
    pub corners: Vec<CornerState>,
}

impl State {
    /// The first corner's (the quarter car's only corner).
    ///
    /// # Panics
    /// Without a corner.
    pub fn corner(&self) -> &CornerState {
        &self.corners[0]
    }

    /// The snapshot of `s`.
    pub(crate) fn of<const N: usize>(s: &PlantState<N>) -> Self {
        Self { body: s.body, corners: s.corners.to_vec() }
    }

    /// The plant state of `N` corners this is a snapshot of, if it has `N` corners.
    pub(crate) fn plant<const N: usize>(&self) -> Option<PlantState<N>> {
        Some(PlantState { body: self.body, corners: self.corners.as_slice().try_into().ok()? })
    }
}

/// Receives recorded samples.
///
/// The time loop takes its recorder as `&mut dyn Recorder`: it calls it only at the output rate
/// (one call per output interval, against a hundred or more fine steps), and a trait object
/// keeps the loop compiled once, in this crate, rather than once per recorder type in every crate
/// that runs it.
pub trait Recorder {
    /// One sample.
    fn record(&mut self, sample: Sample);

    /// Whether the samples of the lead-in (t < 0) are wanted. A recorder that discards them
    /// says so, and a run that shares lead-ins ([`crate::Shared`]) may then start from a shared
    /// onset.
    fn records_lead_in(&self) -> bool {
        true
    }

    /// Whether the recorder wants samples at all (false: the run forms none).
    fn records(&self) -> bool {
        true
    }
}

/// Discards every sample.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoRecorder;

impl Recorder for NoRecorder {
    fn record(&mut self, _sample: Sample) {}

    fn records_lead_in(&self) -> bool {
        false
    }

    fn records(&self) -> bool {
        false
    }
}

/// Keeps every sample in memory.
#[derive(Debug, Default, Clone)]
pub struct VecRecorder {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

impl Recorder for VecRecorder {
    fn record(&mut self, sample: Sample) {
        self.samples.push(sample);
    }
}
