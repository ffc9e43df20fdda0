"""Joint torque controllers (PD, RLC, adaptive RLC, ship-motion feedforward, gravity hold)."""
