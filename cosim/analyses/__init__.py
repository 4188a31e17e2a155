"""Analyses of one scenario: time domain, spectra, sound, stability, friction curve, curving, geometry, track."""
