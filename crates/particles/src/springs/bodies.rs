//! Spring bodies stepped together: each a spring system with its Baraff–Witkin stepper (the state) and the
//! springs worth drawing. Built from a scene by `crate::scene` ([`SpringBodies::from_scene`]).

use super::baraff_witkin::BaraffWitkin;
use super::cloth::SpringSystem;
use crate::{Error, Vec3};

/// One built spring body: its system, its stepper and the springs to draw.
#[derive(Debug)]
pub struct SpringBody {
    /// Its name.
    pub name: String,
    /// The spring system.
    pub system: SpringSystem,
    /// Its Baraff–Witkin stepper (the state).
    pub stepper: BaraffWitkin,
    /// The particle pairs worth drawing (a rope's segments, a cloth's structural springs).
    pub segments: Vec<(usize, usize)>,
}

impl SpringBody {
    /// Every particle's position at the stepper's time.
    pub fn positions(&self) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); self.system.n_particles()];
        self.system
            .positions_at(self.stepper.time(), self.stepper.positions(), &mut out);
        out
    }
}

/// The spring bodies of a scene, stepped together.
#[derive(Debug)]
pub struct SpringBodies {
    /// In scene order.
    pub bodies: Vec<SpringBody>,
}

impl SpringBodies {
    /// Advances every body by h.
    pub fn step(&mut self, h: f64) -> Result<(), Error> {
        for b in &mut self.bodies {
            b.stepper.step(&b.system, h)?;
        }
        Ok(())
    }
}
