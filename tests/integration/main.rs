//! The workspace's one integration-test binary. Each module covers one crate or concept.
//!
//! Heavier property-test runs: `SINEW_PROPTEST_CASES=10000 cargo test --release -p sinew-tests`.

mod alloc_counter;
mod capability;
mod capability_cli;
mod cli;
mod closed_loop_hands;
mod control;
mod core_distribution;
mod core_model;
mod core_properties;
mod default_gains;
mod guided_properties;
mod hardware_loop;
mod identify;
mod identify_cli;
mod identify_sites;
mod mjcf_export;
mod mutations;
mod names;
mod no_alloc;
mod sim_guided;
mod sim_hand;
mod sim_implicit;
mod sim_physics;
mod sim_scenarios;
mod support;
mod urdf_guided;
mod urdf_hands;
