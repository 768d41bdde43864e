//! The zoo's one table: every named problem's row, from which [`NAMES`], [`get`] and [`all`] are derived
//! (and through them `stepwise list` and the CLI's `--problem` errors).

use super::{
    ZooEntry, ZooParams, arenstorf, brusselator, damped, decay, harmonic, hires, kepler, linear,
    logistic, lorenz, riccati, robertson, sine, stiff_linear, van_der_pol,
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

/// The zoo problems whose constants can be changed by name (`stepwise solve --problem van-der-pol --param
/// mu=100`); each row lives in its problem's file, beside the constants' defaults.
pub const PARAMETERS: &[ZooParams] = &[
    decay::PARAMS,
    harmonic::PARAMS,
    lorenz::PARAMS,
    van_der_pol::PARAMS,
];

impl ZooInfo {
    /// The problem's named constants (empty when it has none to change).
    pub fn params(&self) -> &'static [super::ZooParam] {
        PARAMETERS
            .iter()
            .find(|p| p.problem == self.name)
            .map_or(&[], |p| p.params)
    }
}

/// A zoo entry by name with some of its named constants changed (`values` as (name, value) pairs, the others
/// keep their defaults). `InvalidInput` for an unknown problem, or for a name the problem does not have,
/// listing the ones it has. The entry's `reference` is that of the standard constants (exact solutions
/// follow the new constants; reference values do not).
pub fn get_with(name: &str, values: &[(&str, f64)]) -> Result<ZooEntry> {
    let entry = get(name)?;
    if values.is_empty() {
        return Ok(entry);
    }
    let Some(row) = PARAMETERS.iter().find(|p| p.problem == name) else {
        return Err(Error::invalid(format!(
            "problem '{name}' has no parameters to set (problems with parameters: {})",
            PARAMETERS
                .iter()
                .map(|p| p.problem)
                .collect::<Vec<_>>()
                .join(", ")
        )));
    };
    let mut v: Vec<f64> = row.params.iter().map(|p| p.default).collect();
    for (n, x) in values {
        let Some(k) = row.params.iter().position(|p| p.name == *n) else {
            return Err(Error::invalid(format!(
                "problem '{name}' has no parameter '{n}'; its parameters are {}",
                row.params
                    .iter()
                    .map(|p| format!("{} (default {})", p.name, p.default))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        };
        v[k] = *x;
    }
    let mut entry = entry;
    entry.problem = (row.build)(&v);
    Ok(entry)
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
