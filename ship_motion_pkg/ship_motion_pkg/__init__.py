"""Wave spectra, ship response (RAOs) and 6-DOF deck motion; the sea_state node."""
