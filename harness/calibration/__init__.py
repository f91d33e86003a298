"""Calibration of the tether/cage coefficients from records (the paper's Section 4): the
least-squares estimates and the calibration job."""
