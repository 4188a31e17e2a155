"""A wheel (or rail) FMU as a linear structure for the frequency domain.

A third-party FMU carries no modal data the frequency-domain module could read, so its state
space is measured through the FMU: A = dxdot/dx, B = dxdot/du, C = dy/dx by central differences
of the FMU's own calls (exact for a linear model up to round-off), in SI units (the FMU's declared
units converted). Its mobilities are then C (j omega I - A)^-1 B. Its modes are the eigenvalues of A
(one per pair with positive imaginary part), in the order of their frequencies |lambda| / 2 pi; each
mode's shape at the contact is the velocity part C v of its eigenvector v (the direction of its residue).
Their labels come from the FMU's declaration, else from the scenario's wheel definition by the modeshape
(cosim/master/fmu_modes.py); ``label_note`` says how they were found.
"""

from __future__ import annotations

import numpy as np

from components.jacobian import central_difference_jacobian
from components.structures.modal import StateSpace
from cosim.master.blocks import STRUCTURE_INPUTS, STRUCTURE_OUTPUTS
from cosim.master.fmu_modes import declared_modes, label_modes, label_note


class LinearisedStructure:
    def __init__(self, block, labels_from=None, step: float = 1e-3):
        self.name = f"{block.describe()} (linearised)"
        n = block.n_states
        ins = [block.input_names.index(r) for r in STRUCTURE_INPUTS]
        outs = [block.output_names.index(r) for r in STRUCTURE_OUTPUTS]
        fin = np.array([block.si_transform(block.input_names[i])[0] for i in ins])
        fout = np.array([block.si_transform(block.output_names[i])[0] for i in outs])
        x0 = block.initial_states()
        u0 = np.zeros(len(block.input_names))

        def f(x, u):
            block.set_time(0.0)
            block.set_states(x)
            y = np.array(block.outputs(), dtype=float)
            block.set_inputs(u)
            return np.array(block.derivatives(), dtype=float), y

        def in_states(x):
            dx, y = f(x, u0)
            return np.concatenate([dx, y[outs] * fout])         # outputs in SI

        def in_inputs(u_si):
            u = u0.copy()
            u[ins] = u_si / fin                                 # SI inputs in the FMU's units
            return f(x0, u)[0]

        ac = central_difference_jacobian(in_states, x0, step)
        a, c = ac[:n], ac[n:]
        b = central_difference_jacobian(in_inputs, np.zeros(len(ins)), step * fin)
        f(x0, u0)
        self.ss = StateSpace(a, b, c[:4], c[4])
        lam, vec = np.linalg.eig(a)
        keep = lam.imag > 0
        lam, vec = lam[keep], vec[:, keep]
        order = np.argsort(np.abs(lam))
        self._poles = lam[order]
        self.frequency_hz = np.abs(self._poles) / (2 * np.pi)
        #: each mode's velocities at the contact (directions 1, 2, 3, 6), complex, of unit length (not mass-normalised)
        shapes = c[:4] @ vec[:, order]
        self.contact_shape = shapes / np.maximum(np.linalg.norm(shapes, axis=0), 1e-300)
        declared, source = declared_modes(block.path)
        self.modes = label_modes(self.frequency_hz, self.contact_shape, labels_from, declared, source)
        self.labels, self.mode_ids, self.kinds = self.modes.labels, self.modes.mode_ids, self.modes.kinds
        self.label_note = label_note(self.modes, self.frequency_hz)

    def mode_table(self) -> list[dict]:
        """Per mode: frequency, label, how the label was found, and the MAC with the definition's mode."""
        m = self.modes
        return [{"frequency_hz": float(f), "label": lb, "found_by": how,
                 "mac": None if not np.isfinite(q) else round(float(q), 4)}
                for f, lb, how, q in zip(self.frequency_hz, m.labels, m.found_by, m.mac, strict=True)]

    def state_space(self) -> StateSpace:
        return self.ss

    def mobility(self, omega) -> np.ndarray:
        return self.ss.frequency_response(np.atleast_1d(np.asarray(omega, dtype=float)))

    def resonances_hz(self) -> np.ndarray:
        return np.abs(self._poles) / (2 * np.pi)

    def half_power_bandwidths_hz(self) -> np.ndarray:
        return -2 * self._poles.real / (2 * np.pi)

    def nearest_mode(self, frequency_hz: float) -> int:
        return int(np.argmin(np.abs(np.asarray(self.frequency_hz) - frequency_hz)))


__all__ = ["LinearisedStructure"]
