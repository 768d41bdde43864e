//! The integration tests of `stepwise-particles`, in one binary so that the suite links once: one module per
//! subject. The allocation tests, which need their own global allocator, are the `alloc` binary.

mod cloth;
mod emitters;
mod fused;
mod layout;
mod newton_cloth;
mod physics;
mod properties;
mod sparse_implicit;
