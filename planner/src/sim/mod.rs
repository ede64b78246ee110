//! Flight simulation: 6-DOF rigid-body and kinematic parafoil models, software in the
//! loop with the firmware's guidance, Monte Carlo dispersion.
