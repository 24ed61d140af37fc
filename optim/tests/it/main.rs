//! towsteer-optim's integration tests, one binary: the optimisers on test functions and on the
//! plate.

mod checkpoints;
mod constraints;
mod fuzz;
mod plate;
mod test_functions;
