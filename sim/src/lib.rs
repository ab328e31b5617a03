//! `fsmc-sim`: reference plants, RK4, trajectories, disturbances, metrics.
