//! The commands, each with its arguments and what it does, grouped by what they work on.

pub(crate) mod analysis;
pub(crate) mod info;
pub(crate) mod results;
pub(crate) mod run;
pub(crate) mod study;
