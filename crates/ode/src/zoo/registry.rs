//! The zoo's one table: every named problem's row, from which [`NAMES`], [`get`] and [`all`] are derived
//! (and through them `stepwise list` and the CLI's `--problem` errors).

use super::{
    ZooEntry, arenstorf, brusselator, damped, decay, harmonic, hires, kepler, linear, logistic,
    lorenz, riccati, robertson, sine, stiff_linear, van_der_pol,
};
use crate::{Error, Result};

/// One row of the zoo's registry: what is known without building the problem, and how to build it.
#[derive(Debug, Clone, Copy)]
pub struct ZooInfo {
    /// Stable kebab-case name.
    pub name: &'static str,
    /// One line for `stepwise list`.
    pub summary: &'static str,
    /// Builds the entry (allocates; the `brusselator` entry parses its embedded reference).
    pub build: fn() -> ZooEntry,
}

/// Every named zoo problem, in the order `stepwise list` shows them.
pub const REGISTRY: &[ZooInfo] = &[
    logistic::INFO,
    decay::INFO,
    riccati::INFO,
    sine::INFO,
    harmonic::INFO,
    damped::INFO,
    kepler::INFO,
    arenstorf::INFO,
    lorenz::INFO,
    linear::INFO,
    robertson::INFO,
    van_der_pol::INFO,
    stiff_linear::INFO,
    hires::INFO,
    brusselator::INFO,
];

const COUNT: usize = REGISTRY.len();

/// Every zoo name, in [`REGISTRY`] order.
pub const NAMES: &[&str] = &{
    let mut names = [""; COUNT];
    let mut i = 0;
    while i < COUNT {
        names[i] = REGISTRY[i].name;
        i += 1;
    }
    names
};

/// A zoo entry by name; `InvalidInput` listing the names otherwise.
pub fn get(name: &str) -> Result<ZooEntry> {
    match REGISTRY.iter().find(|info| info.name == name) {
        Some(info) => Ok((info.build)()),
        None => Err(Error::invalid(format!(
            "unknown problem '{name}'; known problems: {}",
            NAMES.join(", ")
        ))),
    }
}

/// Every zoo entry.
pub fn all() -> Vec<ZooEntry> {
    REGISTRY.iter().map(|info| (info.build)()).collect()
}
