//! The allocation tests of `stepwise-ode`, in one binary with one counting global allocator: `step()`,
//! adaptive attempts, dense output, event location and implicit steps allocate nothing after construction.
//! The allocator counts per thread, so the harness's other threads never disturb a count (nextest also runs
//! each test in its own process).

use stepwise_tests::alloc_counter::Counting;

#[global_allocator]
static GLOBAL: Counting = Counting;

mod adaptive;
mod fixed;
mod implicit;
mod radau5;
