//! The 6-PGK parallel robot: the hand-written reference model, the paper's
//! simulations and the `pgk` command line.

pub mod reference;
