"""Analyses of runs the way the literature does them (spectra, transfer functions, natural
frequencies, snap loads), the run report, plots and the sensitivity study."""
