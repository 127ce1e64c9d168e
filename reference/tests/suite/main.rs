//! The oracle's integration tests in one binary (one link instead of one per file).

mod cache;
mod classify_oracle;
mod classify_record;
mod integrate_accuracy;
mod psi_accuracy;
mod raycast_images;
