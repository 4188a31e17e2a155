"""The frequency domain: the loop G, H1, H2, Q, its grid, Nyquist and closed-loop roots; no FMI."""
