"""Hand assembly of a stiffness matrix for the modal tests (test_modes, test_linear_modes): written
here, from the elements' levers, with nothing of the library's linearisation in it."""
from __future__ import annotations

import numpy as np


def stiffness(n, elements):
    """K = sum k a a^T over the elements (k, {dof: lever}), a the element's deflection per unit
    displacement of each dof (a mesh: rb_a on the pinion, -rb_b on the gear; a shaft: -1, +1)."""
    K = np.zeros((n, n))
    for k, levers in elements:
        a = np.zeros(n)
        for i, lever in levers.items():
            a[i] = lever
        K += k * np.outer(a, a)
    return K
