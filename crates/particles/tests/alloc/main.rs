//! The allocation tests of `stepwise-particles`, in one binary with the workspace's one counting global
//! allocator (`stepwise_tests::alloc_counter`, counting per thread): the flat world's step and the cloth
//! solvers allocate nothing once warmed up.

use stepwise_tests::alloc_counter::Counting;

#[global_allocator]
static GLOBAL: Counting = Counting;

mod cloth;
mod world;
