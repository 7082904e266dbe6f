"""vfcc: multi-hazard motion-based design of buildings with variable friction cladding connections.

SI units throughout (m, kg, s, N); accelerations in g only at the input/output boundary.
"""

from __future__ import annotations

__version__ = "0.1.0"

#: Standard gravity [m/s2], used to convert records and reported accelerations given in g.
G = 9.80665
