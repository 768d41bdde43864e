//! Drawing, never solving: charts of study data as SVG ([`plot`]), movies of particle scenes and spring
//! bodies as SVG frames with an HTML player ([`view`], from recordings made by [`crate::record`]:
//! [`scene`], [`cloth`]).

pub mod cloth;
pub mod plot;
pub mod scene;
pub mod view;
