"""Control of the VFCC: LQR gain (eqs. 34–35), the clipped law (eq. 36) and the paper's cases.

- :func:`lqr_gain`, :func:`block_diagonal_weights`, :func:`paper_weights`;
- :func:`clipped_command`, :class:`Controller` (passive-on, passive-off, clipped LQR);
- :func:`paper_case` (in :mod:`vfcc.control.cases`): model + devices + controller of UN, ON, OFF, LQR.
"""

from .lqr import LQRWeights, block_diagonal_weights, lqr_gain, paper_weights
from .semiactive import CASE_NAMES, Controller, clipped_command, resolve_case

__all__ = [
    "CASE_NAMES",
    "Controller",
    "LQRWeights",
    "block_diagonal_weights",
    "clipped_command",
    "lqr_gain",
    "paper_weights",
    "resolve_case",
]
